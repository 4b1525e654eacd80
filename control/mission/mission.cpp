#include "control/mission/mission.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string_view>

namespace control {

namespace {
using nlohmann::json;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr const char* kUnsupportedCommand = "unsupported MAV_CMD";

std::string where(const std::string& item, const std::string& field, const std::string& what) {
  return item + ": field '" + field + "': " + what;
}

// Empty, or the first key of `obj` not in `known` (a typo like "captrue"
// must not fly a mission without its captures).
std::string unknown_key(const json& obj, std::initializer_list<std::string_view> known, const std::string& item) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (std::string_view k : known) ok = ok || it.key() == k;
    if (!ok) return where(item, it.key(), "unknown key (a typo? known: " + [&] {
                            std::string list;
                            for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
                            return list;
                          }() + ")");
  }
  return {};
}

// The version key must be present and one of those this reader knows.
std::string check_version(const json& obj, const char* key, int expected, const std::string& item) {
  const auto it = obj.find(key);
  if (it == obj.end()) return where(item, key, "missing (this reader knows version " + std::to_string(expected) + ")");
  if (!it->is_number_integer() || it->get<long long>() != expected) {
    return where(item, key, "version " + it->dump() + " is not known (this reader knows " + std::to_string(expected) + ")");
  }
  return {};
}

// Reads an optional finite number; false (and an error) when present but not one.
bool read_number(const json& obj, const char* key, double& out, const std::string& item, std::string& err,
                 bool required) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) {
    if (required) {
      err = where(item, key, "missing");
      return false;
    }
    return true;
  }
  if (!it->is_number()) {
    err = where(item, key, "must be a number");
    return false;
  }
  out = it->get<double>();
  if (!std::isfinite(out)) {
    err = where(item, key, "must be finite");
    return false;
  }
  return true;
}

// What the readers below build: the mission, or the first problem in words.
struct Parsed {
  Mission mission;
  std::string error;
};

Parsed parse_ours(const json& j) {
  Parsed r;
  const std::string top = "mission";
  r.error = unknown_key(j, {"format", "version", "description", "takeoff_height", "speed", "land", "waypoints"}, top);
  if (r.error.empty()) r.error = check_version(j, "version", 1, top);
  if (!r.error.empty()) return r;
  if (j.contains("description") && !j["description"].is_string()) {
    r.error = where(top, "description", "must be a string");
    return r;
  }
  if (!read_number(j, "takeoff_height", r.mission.takeoff_height, top, r.error, true)) return r;
  if (!read_number(j, "speed", r.mission.speed, top, r.error, false)) return r;
  if (j.contains("land")) {
    if (!j["land"].is_boolean()) {
      r.error = where(top, "land", "must be true or false");
      return r;
    }
    r.mission.land = j["land"].get<bool>();
  }
  const auto it = j.find("waypoints");
  if (it == j.end() || !it->is_array()) {
    r.error = where(top, "waypoints", "missing or not an array");
    return r;
  }
  std::size_t index = 0;
  for (const json& w : *it) {
    const std::string item = "waypoint " + std::to_string(index);
    if (!w.is_object()) {
      r.error = item + ": not an object";
      return r;
    }
    r.error = unknown_key(w, {"x", "y", "z", "yaw_deg", "hold_s", "capture"}, item);
    if (!r.error.empty()) return r;
    Waypoint wp;
    double yaw_deg = 0;
    if (!read_number(w, "x", wp.x, item, r.error, true) || !read_number(w, "y", wp.y, item, r.error, true) ||
        !read_number(w, "z", wp.z, item, r.error, true) || !read_number(w, "yaw_deg", yaw_deg, item, r.error, false) ||
        !read_number(w, "hold_s", wp.hold_s, item, r.error, false)) {
      return r;
    }
    wp.yaw = yaw_deg * kDegToRad;
    if (w.contains("capture")) {
      if (!w["capture"].is_boolean()) {
        r.error = where(item, "capture", "must be true or false");
        return r;
      }
      wp.capture = w["capture"].get<bool>();
    }
    r.mission.waypoints.push_back(wp);
    ++index;
  }
  return r;
}

Parsed parse_plan(const json& j, const GeoReference* ref) {
  Parsed r;
  // The keys QGroundControl writes (its .plan file format, version 1).
  r.error = unknown_key(j, {"fileType", "groundStation", "version", "geoFence", "rallyPoints", "mission"}, "plan");
  if (r.error.empty()) r.error = check_version(j, "version", 1, "plan");
  if (!r.error.empty()) return r;
  const auto mission = j.find("mission");
  if (mission == j.end() || !mission->is_object() || !mission->contains("items") || !(*mission)["items"].is_array()) {
    r.error = where("plan", "mission.items", "missing or not an array");
    return r;
  }
  r.error = unknown_key(*mission,
                        {"cruiseSpeed", "firmwareType", "hoverSpeed", "vehicleType", "version", "plannedHomePosition",
                         "items", "globalPlanAltitudeMode"},
                        "plan mission");
  if (r.error.empty()) r.error = check_version(*mission, "version", 2, "plan mission");
  if (!r.error.empty()) return r;
  PlanBuilder builder(r.mission, ref);
  std::size_t index = 0;
  for (const json& it : (*mission)["items"]) {
    const std::string item = "item " + std::to_string(index) + " (waypoint " + std::to_string(builder.waypoints()) + ")";
    ++index;
    if (!it.is_object()) {
      r.error = item + ": not an object";
      return r;
    }
    if (!it.contains("type") || it["type"] != "SimpleItem") {
      r.error = where(item, "type", "only SimpleItem is supported (no survey or complex items)");
      return r;
    }
    r.error = unknown_key(it,
                          {"type", "autoContinue", "doJumpId", "command", "frame", "params", "coordinate",
                           "AMSLAltAboveTerrain", "Altitude", "AltitudeMode"},
                          item);
    if (!r.error.empty()) return r;
    PlanItem pi;
    if (!it.contains("command") || !it["command"].is_number_integer()) {
      r.error = where(item, "command", "missing or not an integer");
      return r;
    }
    pi.command = it["command"].get<int>();
    pi.frame = it.contains("frame") && it["frame"].is_number_integer() ? it["frame"].get<int>() : -1;
    // Older files: the position in "coordinate" [lat, lon, alt] and 4 params.
    const bool has_coordinate = it.contains("coordinate");
    if (has_coordinate && (!it["coordinate"].is_array() || it["coordinate"].size() != 3)) {
      r.error = where(item, "coordinate", "must be an array of 3 values [latitude, longitude, altitude]");
      return r;
    }
    const std::size_t n_params = it.contains("params") && it["params"].is_array() ? it["params"].size() : 0;
    if (!(n_params == 7 || (has_coordinate && n_params == 4))) {
      r.error = where(item, "params", has_coordinate ? "must be an array of 4 or 7 values" : "must be an array of 7 values");
      return r;
    }
    auto read = [&](const json& v, const std::string& field, double& out) {
      if (v.is_null()) {
        out = 0;  // QGC writes null for unused parameters
      } else if (v.is_number() && std::isfinite(v.get<double>())) {
        out = v.get<double>();
      } else {
        r.error = where(item, field, v.is_number() ? "must be finite" : "must be a number or null");
        return false;
      }
      return true;
    };
    for (std::size_t k = 0; k < n_params; ++k) {
      if (!read(it["params"][k], "params[" + std::to_string(k) + "]", pi.params[k])) return r;
    }
    if (has_coordinate) {
      for (std::size_t k = 0; k < 3; ++k) {
        if (!read(it["coordinate"][k], "coordinate[" + std::to_string(k) + "]", pi.params[4 + k])) return r;
      }
    }
    const PlanItemError e = builder.add(pi);
    if (!e.ok()) {
      std::string what = e.what;
      if (std::string_view(e.field) == "frame") what += ", got " + std::to_string(pi.frame);
      if (std::string_view(e.field) == "command" && std::string_view(e.what) == kUnsupportedCommand) {
        what += " " + std::to_string(pi.command);
      }
      r.error = where(item, e.field, what);
      return r;
    }
  }
  if (const PlanItemError e = builder.finish(); !e.ok()) {
    r.error = where("plan", "mission.items", e.what);
    return r;
  }
  return r;
}
}  // namespace

namespace {

// The whole text to a Parsed; its error, if any, is the reason alone.
Parsed parse_text(std::string_view text, const GeoReference* ref) {
  Parsed r;
  if (text.size() > kMaxMissionBytes) {
    r.error = "too large: " + std::to_string(text.size()) + " bytes (a mission file is at most " +
              std::to_string(kMaxMissionBytes) + ")";
    return r;
  }
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number too large
    // nlohmann's message names the line and column: "[json.exception.parse_error.101]
    // parse error at line 3, column 16: syntax error while parsing ..."
    std::string what = e.what();
    const auto id_end = what.find("] ");
    if (id_end != std::string::npos) what = what.substr(id_end + 2);
    r.error = "not valid JSON: " + what;
    return r;
  }
  if (!j.is_object()) {
    r.error = "top level must be a JSON object";
    return r;
  }
  if (j.contains("fileType")) {
    if (j["fileType"] != "Plan") {
      r.error = where("plan", "fileType", "must be \"Plan\"");
      return r;
    }
    return parse_plan(j, ref);
  }
  if (j.contains("format") && j["format"] == "inspection-mav-mission") return parse_ours(j);
  r.error = "unknown format: neither a QGroundControl .plan (fileType) nor \"format\": \"inspection-mav-mission\"";
  return r;
}

}  // namespace

hal::kit::Result<Mission> parse_mission(std::string_view text, const GeoReference* ref) {
  Parsed r = parse_text(text, ref);
  if (!r.error.empty()) return hal::kit::Error(hal::kit::Errc::invalid_data, r.error);
  return std::move(r.mission);
}

hal::kit::Result<Mission> load_mission_file(const std::string& path, const GeoReference* ref) {
  using hal::kit::Errc;
  using hal::kit::Error;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return Error(Errc::not_found, "cannot open: no such file");
  if (!std::filesystem::is_regular_file(status)) {
    return Error(Errc::invalid_argument, "not a regular file (a directory or a device is not a mission)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error(Errc::io, "cannot open (permissions?)");
  // At most one byte past the cap is read, whatever the file's size claims.
  std::string text(kMaxMissionBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parse_mission(text, ref);
}

// --- the reference point and the item conversion ------------------------------

namespace {
// WGS-84.
constexpr double kEquatorRadius = 6378137.0;
constexpr double kE2 = 6.69437999014e-3;
void radii(double lat_deg, double& meridian, double& normal) {
  const double s = std::sin(lat_deg * kDegToRad);
  const double w = 1.0 - kE2 * s * s;
  normal = kEquatorRadius / std::sqrt(w);
  meridian = kEquatorRadius * (1.0 - kE2) / (w * std::sqrt(w));
}
}  // namespace

bool is_global_frame(int frame) {
  switch (frame) {
    case kFrameGlobal:
    case kFrameGlobalRelativeAlt:
    case kFrameGlobalTerrainAlt:
    case kFrameGlobalInt:
    case kFrameGlobalRelativeAltInt:
    case kFrameGlobalTerrainAltInt: return true;
    default: return false;
  }
}

bool project_global(const GeoReference& ref, int frame, double lat_deg, double lon_deg, double alt_m, double& x,
                    double& y, double& z) {
  if (!is_global_frame(frame) || !std::isfinite(lat_deg) || !std::isfinite(lon_deg) || !std::isfinite(alt_m)) return false;
  double meridian = 0, normal = 0;
  radii(ref.latitude_deg, meridian, normal);
  double dlon = lon_deg - ref.longitude_deg;
  if (dlon > 180) dlon -= 360;  // across the antimeridian
  if (dlon < -180) dlon += 360;
  const double north = (lat_deg - ref.latitude_deg) * kDegToRad * meridian;
  const double east = dlon * kDegToRad * normal * std::cos(ref.latitude_deg * kDegToRad);
  x = north;
  y = -east;
  // Relative to home (the reference point) and above the terrain (the hold's flat floor): as is.
  z = frame == kFrameGlobal || frame == kFrameGlobalInt ? alt_m - ref.altitude_m : alt_m;
  return true;
}

void geodetic_of(const GeoReference& ref, double x, double y, double z, double& lat_deg, double& lon_deg,
                 double& alt_m) {
  double meridian = 0, normal = 0;
  radii(ref.latitude_deg, meridian, normal);
  lat_deg = ref.latitude_deg + x / meridian / kDegToRad;
  lon_deg = ref.longitude_deg + (-y) / (normal * std::cos(ref.latitude_deg * kDegToRad)) / kDegToRad;
  alt_m = ref.altitude_m + z;
}

PlanBuilder::PlanBuilder(Mission& out, const GeoReference* ref) : m_(out), ref_(ref) {
  m_.takeoff_height = Mission{}.takeoff_height;
  m_.speed = Mission{}.speed;
  m_.land = false;
  m_.waypoints.clear();
}

std::size_t PlanBuilder::waypoints() const { return m_.waypoints.size(); }

PlanItemError PlanBuilder::add(const PlanItem& it) {
  const double* p = it.params;
  if (landed_) return {"command", "nothing may follow NAV_LAND (21)"};
  const bool navigation = it.command == 16 || it.command == 22 || it.command == 21;
  double x = p[4], y = p[5], z = p[6];
  if (navigation) {
    if (it.frame == kFrameLocalNed) {  // LOCAL_NED -> z up
      y = -y;
      z = -z;
    } else if (is_global_frame(it.frame)) {
      if (it.command != 21) {  // a landing is where the last waypoint is: its coordinates are not used
        if (ref_ == nullptr) {
          return {"frame", "a global frame needs the hold's reference point (the vehicle description's reference)"};
        }
        if (!project_global(*ref_, it.frame, p[4], p[5], p[6], x, y, z)) return {"params[4]", "must be finite"};
      }
    } else if (it.frame != kFrameLocalEnu) {
      return {"frame", "must be 1 (MAV_FRAME_LOCAL_NED), 4 (MAV_FRAME_LOCAL_ENU) or global 0, 3 or 10"};
    }
  }
  switch (it.command) {
    case 22:  // NAV_TAKEOFF
      if (have_takeoff_ || !m_.waypoints.empty()) return {"command", "NAV_TAKEOFF (22) must come first, once"};
      have_takeoff_ = true;
      m_.takeoff_height = z;
      return {};
    case 16: {  // NAV_WAYPOINT
      Waypoint wp;
      wp.x = x;
      wp.y = y;
      wp.z = z;
      wp.hold_s = p[0];
      wp.yaw = p[3] * kDegToRad;
      m_.waypoints.push_back(wp);
      return {};
    }
    case 21:  // NAV_LAND: at the last waypoint's x, y
      m_.land = true;
      landed_ = true;
      return {};
    case 2000:  // IMAGE_START_CAPTURE
    case 203:   // DO_DIGICAM_CONTROL
      if (m_.waypoints.empty()) return {"command", "a capture needs a waypoint before it"};
      m_.waypoints.back().capture = true;
      return {};
    case 178:  // DO_CHANGE_SPEED
      m_.speed = p[1];
      return {};
    default: return {"command", kUnsupportedCommand};
  }
}

PlanItemError PlanBuilder::finish() const {
  if (!have_takeoff_) return {"mission.items", "no NAV_TAKEOFF (22) item"};
  return {};
}

namespace {

// Empty, or the first problem in words (the item and the field named).
std::string first_problem(const Mission& m, const MissionLimits& lim) {
  if (m.waypoints.empty()) return "mission: field 'waypoints': empty (nothing to fly)";
  if (m.waypoints.size() > lim.max_waypoints) {
    return "mission: field 'waypoints': more than " + std::to_string(lim.max_waypoints);
  }
  const double ceiling = lim.fence.max.z() - lim.fence.margin - lim.clearance;
  if (!(m.takeoff_height >= lim.min_height && m.takeoff_height <= ceiling)) {
    return "mission: field 'takeoff_height': " + std::to_string(m.takeoff_height) + " m is not within [" +
           std::to_string(lim.min_height) + ", " + std::to_string(ceiling) + "]";
  }
  if (!(m.speed > 0 && m.speed <= lim.max_speed)) {
    return "mission: field 'speed': " + std::to_string(m.speed) + " m/s is not within (0, " +
           std::to_string(lim.max_speed) + "]";
  }
  const Geofence& f = lim.fence;
  const double m_in = f.margin + lim.clearance;
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    const Waypoint& w = m.waypoints[i];
    const std::string item = "waypoint " + std::to_string(i);
    auto outside = [&](const char* field, double v, double lo, double hi) {
      return item + ": field '" + field + "': " + std::to_string(v) +
             " m is outside the hold minus its margin and clearance [" + std::to_string(lo) + ", " +
             std::to_string(hi) + "]";
    };
    if (!(w.x >= f.min.x() + m_in && w.x <= f.max.x() - m_in)) {
      return outside("x", w.x, f.min.x() + m_in, f.max.x() - m_in);
    }
    if (!(w.y >= f.min.y() + m_in && w.y <= f.max.y() - m_in)) {
      return outside("y", w.y, f.min.y() + m_in, f.max.y() - m_in);
    }
    if (!(w.z >= lim.min_height && w.z <= f.max.z() - m_in)) {
      return outside("z", w.z, lim.min_height, f.max.z() - m_in);
    }
    if (!std::isfinite(w.yaw)) return item + ": field 'yaw': must be finite";
    if (!(w.hold_s >= 0 && w.hold_s <= lim.max_hold_s)) {
      return item + ": field 'hold_s': " + std::to_string(w.hold_s) + " s is not within [0, " +
             std::to_string(lim.max_hold_s) + "]";
    }
  }
  return {};
}

}  // namespace

hal::kit::Status validate_mission(const Mission& m, const MissionLimits& lim) {
  const std::string bad = first_problem(m, lim);
  if (bad.empty()) return {};
  return hal::kit::Error(hal::kit::Errc::invalid_argument, bad);
}

}  // namespace control
