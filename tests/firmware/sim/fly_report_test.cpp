// The report of a hardware-in-the-loop flight: the same seed and options give
// a byte-identical flight.csv, another seed a different one; the outcome and
// its exit code follow from what happened.
#include <catch2/catch.hpp>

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
  r.latched = control::FailsafeAction::LandHere;
  CHECK(firmware::sim::classify(short_hop(), r) == FlyOutcome::failsafe_landing);
  CHECK(firmware::sim::exit_code(FlyOutcome::failsafe_landing) == 3);
  r.latched = control::FailsafeAction::None;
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
