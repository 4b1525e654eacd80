// The executive without a vehicle model: preflight, arming, the start of the
// take-off, estimator resets, aborts on the floor. Closed-loop flights are in
// tests/integration.
#include <catch2/catch.hpp>
#include <cmath>

#include "control/mission/mission_executive.hpp"

using namespace control;
using Catch::Matchers::Contains;
using Eigen::Vector3d;

namespace {
constexpr hal::TimeNs kPeriod = 5 * hal::kNsPerMs;

Mission simple_mission() {
  Mission m;
  m.takeoff_height = 1.5;
  m.waypoints.push_back({4, 4, 2, 0, 1, true});
  m.waypoints.push_back({6, 4, 2, 0, 0, false});
  return m;
}

struct Bench {
  MissionExecutive exec;
  msg::VehicleEstimate est;
  HealthInputs health;
  hal::TimeNs now = 10 * hal::kNsPerS;

  Bench() {
    est.position = Vector3d(2, 2, 0);
    est.position_valid = true;
    est.position_sigma = 0.03;
    est.height_valid = true;
    refresh();
  }
  void refresh() {
    est.stamp = now;
    health.last_height_ns = health.last_autopilot_ns = health.last_base_ns = now;
    health.battery_voltage = 12.2;
  }
  const ExecutiveOutput& step() {
    now += kPeriod;
    refresh();
    return exec.step(now, est, health);
  }
};

// The message of a refused start, after checking that it was refused for a precondition.
std::string refusal(const hal::kit::Status& s) {
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code() == hal::kit::Errc::failed_precondition);
  return s.error().message();
}
}  // namespace

TEST_CASE("executive: idle sends motors off") {
  Bench b;
  const auto& out = b.step();
  CHECK(out.phase == FlightPhase::Idle);
  CHECK_FALSE(out.setpoint.motors_on);
}

TEST_CASE("executive: a bad mission is rejected before take-off, naming the waypoint and field") {
  Bench b;
  Mission m = simple_mission();
  m.waypoints[1].y = 14.9;  // inside the hold but within the 0.8 m margin
  const hal::kit::Status s = b.exec.start(m, b.now, b.est, b.health);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code() == hal::kit::Errc::invalid_argument);
  CHECK_THAT(s.error().message(), Contains("mission rejected: waypoint 1: field 'y'"));
  CHECK(b.exec.phase() == FlightPhase::Idle);
  CHECK_FALSE(b.step().setpoint.motors_on);
}

TEST_CASE("executive: preflight refuses without a position, without the autopilot, on low battery, in the air") {
  SECTION("position") {
    Bench b;
    b.est.position_valid = false;
    CHECK_THAT(refusal(b.exec.start(simple_mission(), b.now, b.est, b.health)), Contains("position-lost"));
  }
  SECTION("autopilot") {
    Bench b;
    b.health.last_autopilot_ns = b.now - hal::kNsPerS;
    CHECK_THAT(refusal(b.exec.start(simple_mission(), b.now, b.est, b.health)), Contains("autopilot-link-lost"));
  }
  SECTION("battery") {
    Bench b;
    b.health.battery_voltage = 10.6;
    CHECK_THAT(refusal(b.exec.start(simple_mission(), b.now, b.est, b.health)), Contains("battery-low"));
  }
  SECTION("not on the floor") {
    Bench b;
    b.est.position.z() = 1.0;
    b.est.height = 1.0;
    CHECK_THAT(refusal(b.exec.start(simple_mission(), b.now, b.est, b.health)), Contains("not on the floor"));
  }
}

TEST_CASE("executive: arming idles the motors for arming_s, then the take-off reference climbs smoothly") {
  Bench b;
  REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
  const int arming_steps = static_cast<int>(b.exec.config().arming_s / 0.005);
  for (int i = 0; i < arming_steps - 1; ++i) {
    const auto& out = b.step();
    REQUIRE(out.phase == FlightPhase::Arming);
    CHECK(out.setpoint.motors_on);
    CHECK(out.setpoint.thrust == b.exec.config().idle_thrust);
  }
  b.step();
  b.step();
  CHECK(b.exec.phase() == FlightPhase::TakingOff);
  double last_z = b.exec.step(b.now, b.est, b.health).reference.position.z();
  for (int i = 0; i < 200; ++i) {
    const auto& out = b.step();
    CHECK(out.reference.position.z() >= last_z);
    CHECK(out.reference.position.z() - last_z <= b.exec.config().limits.climb_rate * 0.005 + 1e-9);
    last_z = out.reference.position.z();
  }
  CHECK(last_z > 0.05);
  MissionEvent e;
  int phases = 0;
  while (b.exec.pop_event(e)) phases += e.kind == EventKind::PhaseChanged;
  CHECK(phases == 2);  // arming, taking-off
}

TEST_CASE("executive: an estimator reset does not step the command, an unannounced jump does") {
  auto run = [](bool announce) {
    Bench b;
    REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
    for (int i = 0; i < 400; ++i) b.step();  // taking off
    REQUIRE(b.exec.phase() == FlightPhase::TakingOff);
    const double pitch_before = b.step().setpoint.pitch;
    b.est.position += Vector3d(1.0, 0, 0);
    if (announce) {
      ++b.est.reset_count;
      b.est.reset_delta = Vector3d(1.0, 0, 0);
    }
    const double pitch_after = b.step().setpoint.pitch;
    return std::abs(pitch_after - pitch_before);
  };
  CHECK(run(true) < 1e-3);
  CHECK(run(false) > 0.1);
}

TEST_CASE("executive: a failsafe above warn while still on the floor aborts the take-off (disarm)") {
  Bench b;
  REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
  for (int i = 0; i < 50; ++i) b.step();
  b.est.position_sigma = 2.0;  // degraded -> land here, but we are not airborne
  const auto& out = b.step();
  CHECK(out.phase == FlightPhase::Disarmed);
  CHECK_FALSE(out.setpoint.motors_on);
  CHECK(b.exec.latched_failsafe() == FailsafeAction::LandHere);
}

TEST_CASE("executive: a warning is an event, once per new reason, and the flight goes on") {
  Bench b;
  REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
  MissionEvent e;
  while (b.exec.pop_event(e)) {
  }
  for (int i = 0; i < 10; ++i) {
    b.step();
    b.health.battery_voltage = 10.6;  // low, not critical
    b.exec.step(b.now, b.est, b.health);
  }
  int warnings = 0;
  while (b.exec.pop_event(e)) {
    if (e.kind == EventKind::Warning) {
      ++warnings;
      CHECK((e.reasons & kBatteryLow) != 0);
    }
  }
  CHECK(warnings == 1);
  CHECK(b.exec.phase() == FlightPhase::Arming);
}
