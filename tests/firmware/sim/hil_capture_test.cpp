// The captures of a hardware-in-the-loop flight: each capture request of the
// mission stores the camera's real rendered frame (the world's
// FastFloorRenderer through the V4L2 emulator and the uEye driver) with the
// fused pose at its exposure time, into the catalog.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>

#include "firmware/sim/hil_flight.hpp"
#include "firmware/sim/sim_description.hpp"
#include "hal/sim/camera/fast_floor_renderer.hpp"
#include "payload/catalog/image_catalog.hpp"
#include "payload/catalog/pgm.hpp"

namespace cat = payload::catalog;
namespace fsim = firmware::sim;

namespace {

std::string scratch(const char* what) {
  std::random_device rd;
  const auto p = std::filesystem::temp_directory_path() /
                 (std::string("mav_hil_capture_") + what + "_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
  return p.string();
}

std::string read_file(const std::filesystem::path& p) {
  std::string bytes(std::filesystem::file_size(p), '\0');
  std::ifstream in(p, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

// Normalised cross-correlation of two images of the same size.
double correlation(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= static_cast<double>(a.size());
  mb /= static_cast<double>(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  return sab / std::sqrt(saa * sbb);
}

}  // namespace

TEST_CASE("hil: each capture request leaves a row with the rendered frame and the pose at its exposure time") {
  control::Mission m;
  m.takeoff_height = 1.5;
  m.speed = 0.8;
  m.waypoints = {{4.0, 2.5, 1.5, 0.0, 1.0, true}, {4.0, 4.0, 2.0, 0.5, 1.0, true}, {3.0, 4.0, 1.8, 0.5, 0.5, false}};
  fsim::HilConfig cfg;
  cfg.seed = 4;
  cfg.catalog_dir = scratch("flight");
  cfg.mission_name = "capture_test";
  const fsim::HilResult r = fsim::fly_hil(m, cfg);
  REQUIRE(r.start_error.empty());
  REQUIRE(r.reached_end);
  REQUIRE(r.catalog);
  CHECK(r.captures == 2);
  CHECK(r.capture.requests == 2);
  CHECK(r.capture.tagged == 2);
  CHECK(r.capture.worker.stored == 2);
  CHECK(r.capture.no_frame + r.capture.no_pose + r.capture.worker.dropped_queue_full == 0);

  auto opened = cat::ImageCatalog::open(cfg.catalog_dir, cat::OpenMode::read_only);
  REQUIRE(opened.ok());
  const cat::ImageCatalog& catalog = **opened;
  auto rows = catalog.list("capture_test");
  REQUIRE(rows.ok());
  REQUIRE(rows->size() == 2);

  // The world's renderer, rebuilt from its configuration: the same floor, no noise.
  const hal::sim::world::SimWorldConfig wc = fsim::world_config_for(cfg);
  const auto& cs = wc.camera;
  auto texture = std::make_shared<const hal::sim::camera::FloorTexture>(
      hal::sim::camera::mirror_tile(hal::sim::camera::make_synthetic_texture(cs.texture_size, cs.texture_seed)),
      cs.metres_per_texel);
  hal::sim::camera::FastFloorRenderer renderer(cs.intrinsics, texture);

  int item = 0;
  for (const cat::CatalogEntry& e : *rows) {
    INFO("image " << e.id << " item " << e.record.item << " at t " << e.record.t);
    const cat::EntryCheck check = catalog.check(e);
    CHECK(check.ok);  // size, CRC-32 and header against the row
    CHECK(e.record.item == item++);
    CHECK(e.width == 752);
    CHECK(e.height == 480);
    CHECK(e.record.camera.view() == "down");
    CHECK(e.record.exposure_ns > 0);
    CHECK(e.record.position_valid);
    CHECK(e.record.sources.view().find("laser") != std::string_view::npos);
    CHECK(e.record.covariance(0, 0) > 0);
    CHECK(e.record.covariance(0, 0) < 0.01);  // sigma x under 10 cm

    // The pose at the exposure time against the truth then.
    fsim::HilTruthSample truth;
    REQUIRE(fsim::truth_at(r, e.record.t, truth));
    const double err = (e.record.position - truth.position).norm();
    INFO("position error " << err << " m, yaw error " << e.record.yaw - truth.yaw);
    CHECK(err < 0.05);
    CHECK(std::abs(std::remainder(e.record.yaw - truth.yaw, 2 * M_PI)) < 0.03);
    // And the capture was requested at its waypoint.
    const control::Waypoint& w = m.waypoints[static_cast<std::size_t>(e.record.item)];
    CHECK((e.record.position - Eigen::Vector3d(w.x, w.y, w.z)).norm() < 0.3);

    // The stored pixels are the frame the world rendered from the true pose.
    const std::string bytes = read_file(std::filesystem::path(cfg.catalog_dir) / e.file);
    auto pgm = cat::parse_pgm(bytes);
    REQUIRE(pgm.ok());
    Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
    T_WB.linear() = (Eigen::AngleAxisd(truth.yaw, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(truth.pitch, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(truth.roll, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    T_WB.translation() = truth.position;
    std::vector<std::uint8_t> expected(std::size_t{752} * 480);
    REQUIRE(renderer.render(T_WB * cs.T_BC, hal::sim::camera::SensorEffects{}, expected, 752));
    const double ncc = correlation(pgm->pixels, expected);
    INFO("correlation with the floor rendered at the truth " << ncc);
    CHECK(ncc > 0.8);
    // The comparison tells places apart: the floor 10 cm beside it does not match.
    Eigen::Isometry3d beside = T_WB;
    beside.translation().x() += 0.10;
    REQUIRE(renderer.render(beside * cs.T_BC, hal::sim::camera::SensorEffects{}, expected, 752));
    CHECK(correlation(pgm->pixels, expected) < 0.5);
  }
  std::filesystem::remove_all(cfg.catalog_dir);
}

TEST_CASE("hil: a disk without room refuses each capture with its reason, and the flight goes on") {
  control::Mission m;
  m.takeoff_height = 1.5;
  m.speed = 0.8;
  m.waypoints = {{4.0, 2.5, 1.5, 0.0, 1.0, true}, {3.0, 3.5, 1.5, 0.0, 1.0, true}};
  fsim::HilConfig cfg;
  cfg.seed = 4;
  cfg.catalog_dir = scratch("full");
  cfg.catalog_reserve_bytes = std::uint64_t{1} << 62;  // more than any disk has free: every store refused
  const fsim::HilResult r = fsim::fly_hil(m, cfg);
  REQUIRE(r.start_error.empty());
  CHECK(r.reached_end);  // both waypoints flown, landed
  CHECK(r.landed);
  CHECK(r.waypoints_reached == 2);
  CHECK(r.capture.tagged == 2);
  CHECK(r.capture.worker.refused_no_space == 2);
  CHECK(r.capture.worker.stored == 0);
  INFO(r.capture_status);
  CHECK(r.capture_status.find("2 refused (no space)") != std::string::npos);
  CHECK(r.capture_status.find("no space for the capture") != std::string::npos);
  auto opened = cat::ImageCatalog::open(cfg.catalog_dir, cat::OpenMode::read_only);
  REQUIRE(opened.ok());
  CHECK((*opened)->list()->empty());
  CHECK((*opened)->open_report().orphan_images + (*opened)->open_report().temp_files == 0);  // nothing left behind
  std::filesystem::remove_all(cfg.catalog_dir);
}

TEST_CASE("hil: a catalog that cannot be opened stops the flight before it starts") {
  const std::string blocker = scratch("file");
  { std::ofstream(blocker) << "not a folder"; }
  fsim::HilConfig cfg;
  cfg.catalog_dir = blocker + "/catalog";
  control::Mission m;
  m.waypoints = {{4.0, 2.5, 1.5, 0.0, 1.0, true}};
  const fsim::HilResult r = fsim::fly_hil(m, cfg);
  CHECK_FALSE(r.catalog_error.empty());
  CHECK(r.catalog_error.find("catalog") != std::string::npos);
  CHECK(r.max_height == 0);
  std::filesystem::remove(blocker);
}

TEST_CASE("hil: with the ground link every stored capture is reported to the ground station") {
  control::Mission m;
  m.takeoff_height = 1.5;
  m.speed = 0.8;
  m.waypoints = {{4.0, 2.5, 1.5, 0.0, 1.0, true}, {4.0, 4.0, 2.0, 0.5, 1.0, true}, {3.0, 4.0, 1.8, 0.5, 0.5, false}};
  fsim::HilConfig cfg;
  cfg.seed = 4;
  cfg.catalog_dir = scratch("reported");
  cfg.mission_name = "capture_report_test";
  cfg.ground_link = true;
  const fsim::HilResult r = fsim::fly_hil(m, cfg);
  REQUIRE(r.start_error.empty());
  REQUIRE(r.reached_end);
  CHECK(r.capture.worker.stored == 2);
  CHECK(r.captures_reported == 2);  // one CAMERA_IMAGE_CAPTURED each, from the worker's confirmations
  std::filesystem::remove_all(cfg.catalog_dir);
}
