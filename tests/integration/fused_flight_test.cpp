// Closed-loop flights on the fused estimate: the controller flies on the
// estimation loop (100 Hz, same virtual clock as the 200 Hz control loop),
// which sees only the simulated sensors (autopilot attitude + IMU, baro, the
// URG in the hold with its mirror heights, the optical tracker; no camera).
// Sensor faults mid-flight exercise the fusion and the failsafe together.
//
// The missions fly along the y-min bulkhead facing +x, so the wall is on the
// scanner's right, 2.5 m away: the laser has it in range the whole way (in
// the middle of the 20 x 15 m hold the URG's 5.6 m reach nothing; see
// firmware/README.md). About 40 simulated seconds each.
#include <catch2/catch.hpp>
#include <cmath>

#include "firmware/sim/sim_flight.hpp"

using namespace control;
using estimation::fusion::OutReason;
using estimation::fusion::Source;
using firmware::sim::Fault;
using firmware::sim::FlightResult;
using firmware::sim::SimFlightConfig;

namespace {
Mission along_the_wall() {
  Mission m;
  m.takeoff_height = 1.5;
  m.speed = 1.0;
  m.waypoints = {{4.0, 2.5, 2.0, 0.0, 1, true}, {12.0, 2.5, 2.5, 0.0, 2, true}, {5.0, 2.5, 2.0, 0.0, 1, false}};
  return m;
}

SimFlightConfig fused(std::uint64_t seed = 1) {
  SimFlightConfig c = firmware::sim::default_config();
  c.estimator = firmware::sim::Estimator::fusion;
  c.seed = seed;
  c.start_x = 2.5;
  c.start_y = 2.5;
  return c;
}

SimFlightConfig fused_with_fault(Fault::Kind k, double at_s) {
  SimFlightConfig c = fused();
  Fault f;
  f.kind = k;
  f.at_s = at_s;
  c.faults.push_back(f);
  return c;
}

const estimation::fusion::SourceStatus& status(const FlightResult& r, Source s) {
  return r.sources[static_cast<std::size_t>(s)];
}

void check_ended_safe(const FlightResult& r) {
  INFO("final phase " << to_string(r.final_phase) << ", duration " << r.duration_s << " s, failsafe "
                      << to_string(r.latched));
  CHECK(r.start.ok());
  CHECK(r.reached_end);
  CHECK(r.final_phase == FlightPhase::disarmed);
  CHECK(r.landed);
  CHECK(r.wall_collisions == 0);
  CHECK(r.max_floor_impact < 0.8);
}

// Airborne samples, and among them those that had `s` in use.
std::pair<int, int> airborne_with(const FlightResult& r, Source s) {
  int air = 0, with = 0;
  for (const auto& smp : r.samples) {
    if (smp.truth.z() < 0.3) continue;
    ++air;
    with += (smp.sources & firmware::sim::source_bit(s)) != 0 ? 1 : 0;
  }
  return {air, with};
}
}  // namespace

TEST_CASE("fused flight: take-off, waypoints along a bulkhead, landing - on the fusion's estimate within bounds") {
  const Mission m = along_the_wall();
  const FlightResult r = firmware::sim::fly(m, fused());
  check_ended_safe(r);
  CHECK(r.estimator == firmware::sim::Estimator::fusion);
  CHECK(r.latched == FailsafeAction::none);
  CHECK(r.collisions == 0);
  CHECK(r.captures == 2);
  // The estimation loop ran at 100 Hz beside the 200 Hz control loop.
  // (plus 200 cycles in the 2 s on the floor before the start).
  CHECK(r.estimation_cycles * 2 >= r.control_cycles + 398);
  CHECK(r.estimation_cycles * 2 <= r.control_cycles + 404);
  // Stated bounds (10 seeds measured: tracking rms <= 0.05 m, max <= 0.15 m;
  // estimate error x-y rms <= 0.02 m, max <= 0.10 m; z max <= 0.14 m).
  CHECK(r.tracking_rms < 0.08);
  CHECK(r.tracking_max < 0.25);
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    INFO("waypoint " << i);
    CHECK(r.waypoint_error_max[i] >= 0);
    CHECK(r.waypoint_error_max[i] < 0.2);
  }
  CHECK(r.estimate_error_xy_rms < 0.05);
  CHECK(r.estimate_error_xy_max < 0.2);
  CHECK(r.estimate_error_z_max < 0.25);
  // Every source was in use, along the wall the laser nearly all the time.
  CHECK(status(r, Source::laser).used > 200);
  CHECK(status(r, Source::mirror_height).used > 200);
  CHECK(status(r, Source::tracker).used > 200);
  CHECK(status(r, Source::baro).used > 1000);
  CHECK_FALSE(status(r, Source::ground_camera).enabled);
  CHECK(r.source_active_fraction[static_cast<std::size_t>(Source::laser)] > 0.9);
  const auto [air, with_laser] = airborne_with(r, Source::laser);
  CHECK(air > 400);
  CHECK(with_laser > air * 9 / 10);
  CHECK(r.late_inputs == 0);
}

TEST_CASE("fused flight: deterministic for a seed") {
  Mission m;
  m.takeoff_height = 1.5;
  m.waypoints = {{6.0, 2.5, 2.0, 0.0, 0, false}};
  const FlightResult a = firmware::sim::fly(m, fused(3)), b = firmware::sim::fly(m, fused(3));
  REQUIRE(a.samples.size() == b.samples.size());
  CHECK(a.samples.back().truth == b.samples.back().truth);
  CHECK(a.samples.back().estimate == b.samples.back().estimate);
  CHECK(a.estimate_error_xy_rms == b.estimate_error_xy_rms);
  const FlightResult c = firmware::sim::fly(m, fused(4));
  CHECK(c.samples.back().estimate != a.samples.back().estimate);  // the seed reaches the sensors
}

TEST_CASE("fused flight: laser unplugged mid-mission - the fusion says laser and mirror heights out, the flight ends safe") {
  const FlightResult r = firmware::sim::fly(along_the_wall(), fused_with_fault(Fault::Kind::laser_unplugged, 10));
  check_ended_safe(r);
  CHECK(r.sensor_stats.scans_unplugged > 100);
  // The fusion's health: no scan since the cable came out.
  CHECK_FALSE(status(r, Source::laser).active);
  CHECK(status(r, Source::laser).reason == OutReason::timeout);
  CHECK(status(r, Source::laser).dropouts >= 1);
  CHECK_FALSE(status(r, Source::mirror_height).active);
  CHECK(status(r, Source::mirror_height).reason == OutReason::timeout);
  // After the fault only the tracker fixes x-y: no airborne sample has the laser in use after 11 s.
  for (const auto& s : r.samples) {
    if (s.t > 11.0) CHECK((s.sources & firmware::sim::source_bit(Source::laser)) == 0);
  }
  // The tracker alone carries the estimate; where an occlusion outlasts the
  // fusion's position timeout the failsafe descends blind (control/failsafe:
  // position lost), else the mission completes. Either way it is one of those.
  INFO("failsafe " << to_string(r.latched));
  if (r.latched == FailsafeAction::none) {
    CHECK(r.waypoint_error_max[2] >= 0);
  } else {
    CHECK(r.latched == FailsafeAction::descend_blind);
    CHECK((r.latched_reasons & kPositionLost) != 0);
  }
}

TEST_CASE("fused flight: tracker lost mid-mission - the laser carries the estimate and the mission completes") {
  const FlightResult r = firmware::sim::fly(along_the_wall(), fused_with_fault(Fault::Kind::tracker_lost, 10));
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::none);
  CHECK(r.sensor_stats.fixes_lost_by_fault > 200);
  CHECK_FALSE(status(r, Source::tracker).active);
  CHECK(status(r, Source::tracker).reason == OutReason::timeout);
  CHECK(status(r, Source::laser).active);
  for (const auto& w : r.waypoint_error_max) CHECK(w >= 0);
  // Laser odometry drifts without the tracker: wider bounds (6 seeds: <= 0.38 m).
  CHECK(r.estimate_error_xy_max < 0.6);
  CHECK(r.tracking_max < 0.6);
}

TEST_CASE("fused flight: an estimate fault still reaches the failsafe through the fusion's output") {
  const FlightResult r = firmware::sim::fly(along_the_wall(), fused_with_fault(Fault::Kind::height_lost, 8));
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::land_here);
  CHECK(r.latched_reasons == kHeightLost);
}
