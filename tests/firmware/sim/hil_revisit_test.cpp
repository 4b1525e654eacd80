// A revisit in hardware-in-the-loop simulation: a flight takes a picture, the
// revisit mission made from its catalog row (firmware/tools/revisit.hpp) is
// flown in a new flight, and the new picture's floor footprint, from the
// truth at both exposure times, lies on the old one's.
#include <catch2/catch.hpp>

#include <filesystem>
#include <random>
#include <string>

#include "firmware/sim/hil_flight.hpp"
#include "firmware/tools/revisit.hpp"
#include "payload/catalog/floor_footprint.hpp"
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
