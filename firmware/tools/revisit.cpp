#include "firmware/tools/revisit.hpp"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace firmware::tools {

namespace cat = payload::catalog;
using hal::kit::Errc;
using hal::kit::Error;

bool revisit_waypoint(const cat::CaptureRecord& r, const cat::DownCamera& camera, const RevisitOptions& options,
                      control::Waypoint& w, const char*& why) noexcept {
  w = control::Waypoint{};
  w.x = r.position.x();
  w.y = r.position.y();
  w.z = r.position.z();
  w.yaw = r.yaw;
  w.hold_s = options.hold_s;
  w.capture = true;
  if (options.standoff) {
    const double h = *options.standoff;
    if (!std::isfinite(h) || h <= 0.0) {
      why = "the stand-off must be a height > 0 m";
      return false;
    }
    Eigen::Vector2d target;
    if (!cat::centre_floor_point(camera, cat::body_pose(r), target)) {
      why = "the image's centre ray does not meet the floor";
      return false;
    }
    // Level at the image's yaw, the body at the origin: where the camera is and where its centre ray lands.
    cat::CaptureRecord level;
    level.yaw = r.yaw;
    const Eigen::Isometry3d T0 = cat::body_pose(level);
    const double camera_z = (T0 * camera.T_BS).translation().z();
    level.position = Eigen::Vector3d(0.0, 0.0, h - camera_z);
    Eigen::Vector2d lands;
    if (!cat::centre_floor_point(camera, cat::body_pose(level), lands)) {
      why = "a level camera does not look at the floor";
      return false;
    }
    w.x = target.x() - lands.x();
    w.y = target.y() - lands.y();
    w.z = h - camera_z;
  }
  return true;
}

hal::kit::Result<control::Mission> revisit_mission(const cat::CatalogEntry& image, const cat::DownCamera& camera,
                                                   const RevisitOptions& options) {
  control::Waypoint w;
  const char* why = "";
  if (!revisit_waypoint(image.record, camera, options, w, why)) return Error{Errc::invalid_argument, why};
  control::Mission m;
  m.takeoff_height = w.z;  // straight up to the picture's height, then across
  m.speed = options.speed;
  m.land = true;
  m.waypoints = {w};
  control::MissionExecutive check(options.executive);
  if (const hal::kit::Status s = check.load(m); !s) return s.error();
  return m;
}

std::string mission_json(const control::Mission& m, const std::string& description) {
  nlohmann::ordered_json j;
  j["format"] = "inspection-mav-mission";
  j["version"] = 1;
  j["description"] = description;
  j["takeoff_height"] = m.takeoff_height;
  j["speed"] = m.speed;
  j["land"] = m.land;
  nlohmann::ordered_json wps = nlohmann::ordered_json::array();
  for (const control::Waypoint& w : m.waypoints) {
    nlohmann::ordered_json o;
    o["x"] = w.x;
    o["y"] = w.y;
    o["z"] = w.z;
    o["yaw_deg"] = w.yaw * 180.0 / 3.14159265358979323846;
    o["hold_s"] = w.hold_s;
    o["capture"] = w.capture;
    wps.push_back(o);
  }
  j["waypoints"] = wps;
  return j.dump(2) + "\n";
}

}  // namespace firmware::tools
