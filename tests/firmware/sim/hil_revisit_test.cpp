// A revisit in hardware-in-the-loop simulation: a flight takes a picture, the
// revisit mission made from its catalog row (firmware/tools/revisit.hpp) is
// flown in a new flight, and the new picture's floor footprint, from the
// truth at both exposure times, lies on the old one's; and the same for a
// picture that shows a wall, on the wall.
#include <catch2/catch.hpp>

#include <filesystem>
#include <random>
#include <sstream>
#include <string>

#include "firmware/sim/hil_flight.hpp"
#include "firmware/tools/revisit.hpp"
#include "payload/catalog/floor_footprint.hpp"
#include "payload/catalog/hold_footprint.hpp"
#include "payload/catalog/image_catalog.hpp"

namespace cat = payload::catalog;
namespace fsim = firmware::sim;

namespace {

struct Scratch {
  std::filesystem::path path;
  explicit Scratch(const char* what) {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() /
           (std::string("mav_hil_revisit_") + what + "_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

// The one image a flight stored, and the footprint the truth at its exposure time gives.
struct Picture {
  cat::CatalogEntry entry;
  std::array<Eigen::Vector2d, 4> footprint;
  cat::CaptureRecord truth;  // the pose at the exposure time
};

Picture fly_and_pick(const control::Mission& m, fsim::HilConfig cfg, const std::string& dir, std::size_t index,
                     const cat::DownCamera& camera) {
  cfg.catalog_dir = dir;
  const fsim::HilResult r = fsim::fly_hil(m, cfg);
  REQUIRE(r.start_error.empty());
  REQUIRE(r.reached_end);
  auto opened = cat::ImageCatalog::open(dir, cat::OpenMode::read_only);
  REQUIRE(opened.ok());
  auto rows = (*opened)->list();
  REQUIRE(rows.ok());
  REQUIRE(rows->size() > index);
  Picture p;
  p.entry = (*rows)[index];
  fsim::HilTruthSample truth;
  REQUIRE(fsim::truth_at(r, p.entry.record.t, truth));
  cat::CaptureRecord at_truth;
  at_truth.position = truth.position;
  at_truth.roll = truth.roll;
  at_truth.pitch = truth.pitch;
  at_truth.yaw = truth.yaw;
  p.truth = at_truth;
  REQUIRE(cat::floor_footprint(camera, cat::body_pose(at_truth), p.footprint));
  return p;
}

cat::DownCamera down_camera(const firmware::VehicleDescription& v) {
  cat::DownCamera c;
  c.model = v.camera.calibration;
  c.T_BS = v.camera.calibration.T_BS;
  return c;
}

}  // namespace

TEST_CASE("hil: a revisit's picture covers the old one's floor footprint, and a close-up lies inside it") {
  fsim::HilConfig cfg;
  cfg.seed = 6;
  const cat::DownCamera camera = down_camera(cfg.vehicle);
  control::Mission survey;
  survey.takeoff_height = 2.0;
  survey.speed = 0.8;
  survey.waypoints = {{5.0, 3.0, 2.0, 0.6, 1.0, true}, {3.0, 4.0, 2.0, 0.0, 0.5, false}};
  Scratch first("first"), again("again"), close("close");
  const Picture old_picture = fly_and_pick(survey, cfg, first.path.string(), 0, camera);
  const double old_area = cat::polygon_area(old_picture.footprint);

  // Back to the pose: at least 80 % of the new picture's floor is the old one's, and the other way round.
  {
    const auto m = firmware::tools::revisit_mission(old_picture.entry, camera, {});
    REQUIRE(m.ok());
    cfg.seed = 7;  // another flight: other noise, other wind of the controller's making
    const Picture p = fly_and_pick(*m, cfg, again.path.string(), 0, camera);
    const double area = cat::polygon_area(p.footprint);
    const double common = cat::overlap_area(p.footprint, old_picture.footprint);
    INFO("old footprint " << old_area << " m^2, new " << area << " m^2, common " << common << " m^2");
    CHECK(common / area >= 0.8);
    CHECK(common / old_area >= 0.8);
    CHECK(area == Approx(old_area).epsilon(0.05));  // the same height
  }
  // A close-up with the camera 1 m above the floor: a quarter of the floor, inside the old picture.
  {
    firmware::tools::RevisitOptions o;
    o.standoff = 1.0;
    const auto m = firmware::tools::revisit_mission(old_picture.entry, camera, o);
    REQUIRE(m.ok());
    cfg.seed = 8;
    const Picture p = fly_and_pick(*m, cfg, close.path.string(), 0, camera);
    const double area = cat::polygon_area(p.footprint);
    const double common = cat::overlap_area(p.footprint, old_picture.footprint);
    INFO("old footprint " << old_area << " m^2, close-up " << area << " m^2, common " << common << " m^2");
    CHECK(common / area >= 0.8);
    CHECK(area < 0.4 * old_area);  // closer: less floor, more detail
  }
}

TEST_CASE("hil: a revisit of a picture that shows a wall shows the same part of the wall") {
  fsim::HilConfig cfg;
  cfg.seed = 9;
  const cat::DownCamera camera = down_camera(cfg.vehicle);
  const hal::sim::world::SimWorldConfig wc = fsim::world_config_for(cfg);
  cat::HoldBox hold;
  hold.min = wc.vehicle.hold.min;
  hold.max = wc.vehicle.hold.max;
  // 1.5 m from the south wall (x = 0), 3.5 m up: the picture's back edge reaches past the wall's foot.
  control::Mission survey;
  survey.takeoff_height = 3.5;
  survey.speed = 0.8;
  survey.waypoints = {{1.5, 7.5, 3.5, 0.0, 1.0, true}};
  Scratch first("wall_first"), again("wall_again");
  const Picture old_picture = fly_and_pick(survey, cfg, first.path.string(), 0, camera);
  const auto on_wall = [&](const cat::CaptureRecord& pose) {
    for (const cat::SurfaceFootprint& f : cat::hold_footprints(camera, cat::body_pose(pose), hold)) {
      if (f.surface == cat::Surface::south) return f;
    }
    return cat::SurfaceFootprint{};
  };
  const cat::SurfaceFootprint old_wall = on_wall(old_picture.truth);
  REQUIRE(old_wall.area > 0.5);
  // The catalog finds it by a point of the wall in its middle.
  Eigen::Vector2d middle = Eigen::Vector2d::Zero();
  for (const auto& p : old_wall.polygon) middle += p / static_cast<double>(old_wall.polygon.size());
  {
    auto opened = cat::ImageCatalog::open(first.path.string(), cat::OpenMode::read_only);
    REQUIRE(opened.ok());
    const auto rows = (*opened)->covering(cat::Surface::south, middle, camera, hold);
    REQUIRE(rows.ok());
    CHECK(rows->size() == 1);
  }
  const auto m = firmware::tools::revisit_mission(old_picture.entry, camera, {});
  REQUIRE(m.ok());
  cfg.seed = 10;
  const Picture p = fly_and_pick(*m, cfg, again.path.string(), 0, camera);
  const cat::SurfaceFootprint new_wall = on_wall(p.truth);
  REQUIRE(new_wall.area > 0.0);
  const double common = cat::overlap_area(new_wall.polygon, old_wall.polygon);
  const auto pose_text = [](const cat::CaptureRecord& r) {
    std::ostringstream o;
    o << "(" << r.position.transpose() << ") roll " << r.roll << " pitch " << r.pitch << " yaw " << r.yaw;
    return o.str();
  };
  INFO("old on the wall " << old_wall.area << " m^2 from " << pose_text(old_picture.truth) << ", new " << new_wall.area
                          << " m^2 from " << pose_text(p.truth) << ", common " << common << " m^2");
  // The revisit shows at least 80 % of what the old picture showed of the wall. Not the other way round: a
  // wall seen at a grazing angle grows fast with the tilt, and the capture does not wait for the vehicle to be
  // level (seed 10: exposed at roll 4.1, pitch 4.0 deg against the wind, 9.23 m^2 of wall, of which the old
  // picture's 7.12 m^2 are 6.71).
  CHECK(common / old_wall.area >= 0.8);
  CHECK(common / new_wall.area >= 0.5);
}
