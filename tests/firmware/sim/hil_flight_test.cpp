// The flight image's topology flies in hardware-in-the-loop simulation: the
// real URG and AscTec drivers over their wire protocols, the camera through
// the V4L2 backend and the ground-camera odometer, the estimation loop, the
// control loop with the mission executive and the motor sequences, against
// the simulated world (hal/sim/world) on one lockstep schedule.
#include <catch2/catch.hpp>

#include "firmware/sim/hil_flight.hpp"
#include "tests/firmware/sim/hil_missions.hpp"

using firmware::sim::HilConfig;
using firmware::sim::HilResult;

namespace {
using hil_missions::short_hop;

void check_flew_and_landed(const HilResult& r) {
  INFO("start error '" << r.start_error << "', final phase " << control::to_string(r.final_phase) << ", "
                       << r.duration_s << " s, max height " << r.max_height << " m, waypoints "
                       << r.waypoints_reached);
  REQUIRE(r.start_error.empty());
  CHECK(r.max_height > 1.2);               // it took off and climbed
  CHECK(r.waypoints_reached == 1);         // flew to its waypoint
  CHECK(r.reached_end);                    // landed and disarmed by itself
  CHECK(r.landed);
  CHECK(r.wall_collisions == 0);
  CHECK(r.commander.starts == 1);          // the ARM7 confirmed the stick start
  CHECK(r.commander.stops == 1);           // and the stick stop
}
}  // namespace

TEST_CASE("hil: a short mission flies through the real drivers with the camera in the loop, and lands") {
  HilConfig cfg;
  cfg.seed = 3;
  const HilResult r = firmware::sim::fly_hil(short_hop(), cfg);
  check_flew_and_landed(r);
  CHECK(r.captures == 1);
  CHECK(r.frames_processed > 200);         // the odometer ran on the rendered frames
  CHECK(r.estimate_error_xy_rms < 0.10);   // the fused estimate it flew on
}

TEST_CASE("hil: same seed, same flight") {
  HilConfig cfg;
  cfg.seed = 5;
  cfg.camera = false;  // the determinism of the drivers' path; the camera's has its own test
  const HilResult a = firmware::sim::fly_hil(short_hop(), cfg);
  const HilResult b = firmware::sim::fly_hil(short_hop(), cfg);
  REQUIRE(a.samples.size() == b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    INFO("sample " << i);
    REQUIRE(a.samples[i].truth == b.samples[i].truth);
    REQUIRE(a.samples[i].estimate == b.samples[i].estimate);
  }
}
