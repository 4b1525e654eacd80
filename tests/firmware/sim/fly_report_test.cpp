// The report of a hardware-in-the-loop flight: the same seed and options give
// a byte-identical flight.csv, another seed a different one; the outcome and
// its exit code follow from what happened.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "firmware/sim/fly_report.hpp"
#include "tests/firmware/sim/hil_missions.hpp"

using firmware::sim::FlyOutcome;
using firmware::sim::HilConfig;
using firmware::sim::HilResult;

namespace {
using hil_missions::short_hop;

HilResult fly(std::uint64_t seed) {
  HilConfig cfg;
  cfg.seed = seed;
  cfg.camera = false;  // the drivers' path only: fast
  return firmware::sim::fly_hil(short_hop(), cfg);
}
}  // namespace

TEST_CASE("fly report: the same seed and options give a byte-identical flight.csv, another seed a different one") {
  const HilResult a = fly(7), b = fly(7), c = fly(8);
  const std::string ca = firmware::sim::flight_csv(a), cb = firmware::sim::flight_csv(b),
                    cc = firmware::sim::flight_csv(c);
  REQUIRE(a.samples.size() > 100);  // it flew (10 Hz, more than 10 s)
  CHECK(ca.rfind("t,x,y,z,yaw,est_x", 0) == 0);
  CHECK(ca == cb);
  CHECK(firmware::sim::events_csv(a) == firmware::sim::events_csv(b));
  CHECK(firmware::sim::captures_csv(a) == firmware::sim::captures_csv(b));
  CHECK(ca != cc);
}

TEST_CASE("fly report: a completed short hop exits 0, names its capture and writes each step's timing") {
  const HilResult r = fly(3);
  REQUIRE(firmware::sim::classify(short_hop(), r) == FlyOutcome::completed);
  CHECK(firmware::sim::exit_code(FlyOutcome::completed) == 0);
  CHECK(r.capture_list.size() == 1);
  CHECK(r.capture_list[0].waypoint == 0);
  CHECK((r.capture_list[0].position - Eigen::Vector3d(4.0, 2.5, 1.5)).norm() < 0.3);
  CHECK(firmware::sim::landing_distance(short_hop(), r) < 0.5);
  const std::string timing = firmware::sim::timing_txt(r);
  for (const char* step : {"world", "control", "estimation", "operator"}) {
    INFO(step);
    CHECK(timing.find(step) != std::string::npos);
  }
  REQUIRE(!r.timing.empty());
  for (const auto& t : r.timing) {
    INFO(t.name);
    CHECK(t.runs > 0);
    CHECK(t.p50_us <= t.p99_us);
    CHECK(t.p99_us <= t.max_us);
  }
  const std::string summary = firmware::sim::summary_txt(short_hop(), r, {});
  CHECK(summary.find("outcome       completed (exit 0") != std::string::npos);
  CHECK(summary.find("1 of 1 reached") != std::string::npos);
}

TEST_CASE("fly report: outcomes: a contact is a crash, no landing by the time limit exits 4 too, landing short of the mission is a failsafe landing") {
  HilResult r;
  r.landed = true;
  r.reached_end = true;
  r.waypoints_reached = 1;
  CHECK(firmware::sim::classify(short_hop(), r) == FlyOutcome::completed);
  r.latched = control::FailsafeAction::land_here;
  CHECK(firmware::sim::classify(short_hop(), r) == FlyOutcome::failsafe_landing);
  CHECK(firmware::sim::exit_code(FlyOutcome::failsafe_landing) == 3);
  r.latched = control::FailsafeAction::none;
  r.waypoints_reached = 0;
  CHECK(firmware::sim::classify(short_hop(), r) == FlyOutcome::failsafe_landing);
  r.wall_collisions = 1;
  CHECK(firmware::sim::classify(short_hop(), r) == FlyOutcome::crashed);
  CHECK(firmware::sim::exit_code(FlyOutcome::crashed) == 4);
  r.wall_collisions = 0;
  r.floor_collisions = 1;  // a hard landing
  CHECK(firmware::sim::classify(short_hop(), r) == FlyOutcome::crashed);
  r.floor_collisions = 0;
  r.landed = false;
  CHECK(firmware::sim::classify(short_hop(), r) == FlyOutcome::did_not_land);
  CHECK(firmware::sim::exit_code(FlyOutcome::did_not_land) == 4);
  r.start_error = "item 2 (waypoint 1): field 'z': outside the hold";
  CHECK(firmware::sim::classify(short_hop(), r) == FlyOutcome::refused);
  CHECK(firmware::sim::exit_code(FlyOutcome::refused) == 2);
}

TEST_CASE("fly report: the surveyor's report references every capture, and every image it links exists as a PNG") {
  namespace fsys = std::filesystem;
  std::random_device rd;
  const fsys::path dir = fsys::temp_directory_path() / ("mav_fly_survey_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
  fsys::create_directories(dir);
  control::Mission m = short_hop();
  m.waypoints.push_back({3.0, 3.5, 2.0, 1.0, 0.5, true});
  HilConfig cfg;
  cfg.seed = 3;
  cfg.catalog_dir = (dir / "catalog").string();
  cfg.mission_name = "survey_test";
  const HilResult r = firmware::sim::fly_hil(m, cfg);
  REQUIRE(r.start_error.empty());
  REQUIRE(r.capture.worker.stored == 2);
  firmware::sim::FlyRunInfo info;
  info.mission_name = "survey_test";
  info.mission_path = "survey_test.json";
  const hal::kit::Status written = firmware::sim::write_survey_report(dir.string(), m, r, info, cfg);
  INFO((written ? std::string() : written.error().message()));
  REQUIRE(written);

  std::string html(fsys::file_size(dir / "report.html"), '\0');
  std::ifstream in(dir / "report.html", std::ios::binary);
  in.read(html.data(), static_cast<std::streamsize>(html.size()));
  CHECK(html.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK(html.find("</html>") != std::string::npos);
  CHECK(html.find("<script") == std::string::npos);  // nothing to run, nothing to fail in a console
  // Nothing fetched from anywhere: the only URL is the SVG namespace.
  std::size_t urls = 0, at = 0;
  while ((at = html.find("http", at)) != std::string::npos) {
    CHECK(html.compare(at, 26, "http://www.w3.org/2000/svg") == 0);
    ++urls;
    ++at;
  }
  CHECK(urls >= 1);
  CHECK(html.find("<polyline class=\"planned\"") != std::string::npos);
  CHECK(html.find("<polyline class=\"flown\"") != std::string::npos);
  for (const char* source : {"ground_camera", "laser", "mirror_height", "baro", "tracker"}) {
    INFO(source);
    CHECK(html.find(std::string("<tr><td>") + source + "</td><td>") != std::string::npos);
  }
  // Each capture: a marker and a table row that link its image, a footprint, and the PNG beside the report.
  auto count = [&html](const std::string& what) {
    std::size_t n = 0, p = 0;
    while ((p = html.find(what, p)) != std::string::npos) {
      ++n;
      p += what.size();
    }
    return n;
  };
  CHECK(count("<a class=\"marker\"") == 2);
  CHECK(count("<polygon class=\"footprint\"") == 2);
  CHECK(count("<tr id=\"image-") == 2);
  for (int id : {1, 2}) {
    const std::string href = "report_images/" + std::to_string(id) + ".png";
    INFO(href);
    CHECK(count("href=\"" + href + "\"") == 2);  // the marker and the table
    CHECK(count("src=\"" + href + "\"") == 1);   // the thumbnail
    std::ifstream png(dir / href, std::ios::binary);
    REQUIRE(png.good());
    std::string head(24, '\0');
    png.read(head.data(), 24);
    CHECK(head.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0);
    CHECK(head.compare(12, 4, "IHDR") == 0);
    const auto be32 = [&head](std::size_t i) {
      return (std::uint32_t{static_cast<std::uint8_t>(head[i])} << 24) | (std::uint32_t{static_cast<std::uint8_t>(head[i + 1])} << 16) |
             (std::uint32_t{static_cast<std::uint8_t>(head[i + 2])} << 8) | std::uint32_t{static_cast<std::uint8_t>(head[i + 3])};
    };
    CHECK(be32(16) == 752);
    CHECK(be32(20) == 480);
  }
  CHECK(html.find("checksum ok") != std::string::npos);
  CHECK(html.find("BAD") == std::string::npos);
  fsys::remove_all(dir);
}
