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

  Bench() : Bench(ExecutiveConfig{}) {}
  explicit Bench(const ExecutiveConfig& c) : exec(c) {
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
  CHECK(out.phase == FlightPhase::idle);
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
  CHECK(b.exec.phase() == FlightPhase::idle);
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
    REQUIRE(out.phase == FlightPhase::arming);
    CHECK(out.setpoint.motors_on);
    CHECK(out.setpoint.thrust == b.exec.config().idle_thrust);
  }
  b.step();
  b.step();
  CHECK(b.exec.phase() == FlightPhase::taking_off);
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
  while (b.exec.pop_event(e)) phases += e.kind == EventKind::phase_changed;
  CHECK(phases == 2);  // arming, taking-off
}

TEST_CASE("executive: an estimator reset does not step the command, an unannounced jump does") {
  auto run = [](bool announce) {
    Bench b;
    REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
    for (int i = 0; i < 400; ++i) b.step();  // taking off
    REQUIRE(b.exec.phase() == FlightPhase::taking_off);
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
  CHECK(out.phase == FlightPhase::disarmed);
  CHECK_FALSE(out.setpoint.motors_on);
  CHECK(b.exec.latched_failsafe() == FailsafeAction::land_here);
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
    if (e.kind == EventKind::warning) {
      ++warnings;
      CHECK((e.reasons & kBatteryLow) != 0);
    }
  }
  CHECK(warnings == 1);
  CHECK(b.exec.phase() == FlightPhase::arming);
}

namespace {
// Arms and climbs past the airborne height (the bench has no vehicle: the
// estimate is moved by hand).
void take_off(Bench& b) {
  REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
  while (b.exec.phase() == FlightPhase::arming) b.step();
  REQUIRE(b.exec.phase() == FlightPhase::taking_off);
  b.est.position.z() = 1.0;
  b.est.height = 1.0;
  b.step();
  REQUIRE(b.exec.airborne());
}
// Takes off, the estimate following the take-off reference up to height z.
void climb_to(Bench& b, double z) {
  take_off(b);
  b.est.position.z() = b.est.height = 0.0;
  for (int i = 0; i < 4000 && b.est.position.z() < z; ++i) {
    const ExecutiveOutput& out = b.step();
    REQUIRE(out.phase == FlightPhase::taking_off);
    b.est.position.z() = b.est.height = out.reference.position.z();
  }
  REQUIRE(b.est.position.z() >= z);
}
// Lands from where the vehicle is, the estimate following the reference down to height z, over the point.
const ExecutiveOutput& descend_to(Bench& b, double z) {
  const ExecutiveOutput* out = &b.step();
  for (int i = 0; i < 4000 && b.est.position.z() > z; ++i) {
    b.est.position.z() = b.est.height = out->reference.position.z();
    out = &b.step();
  }
  return *out;
}
int count_events(MissionExecutive& exec, EventKind kind) {
  MissionEvent e;
  int n = 0;
  while (exec.pop_event(e)) n += e.kind == kind;
  return n;
}
}  // namespace

TEST_CASE("executive: arming waits for the autopilot to report its motors running") {
  Bench b;
  b.health.motors_running = false;
  REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
  for (int i = 0; i < 400; ++i) REQUIRE(b.step().phase == FlightPhase::arming);  // 2 s, longer than arming_s
  b.health.motors_running = true;
  const int arming_steps = static_cast<int>(b.exec.config().arming_s / 0.005);
  for (int i = 0; i < arming_steps - 1; ++i) REQUIRE(b.step().phase == FlightPhase::arming);
  b.step();
  b.step();
  CHECK(b.exec.phase() == FlightPhase::taking_off);
}

TEST_CASE("executive: motors that never start abandon the take-off after motor_start_timeout_s, with the reason") {
  Bench b;
  b.health.motors_running = false;
  REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
  int steps = 0;
  while (b.step().phase == FlightPhase::arming) ++steps;
  CHECK(steps == Approx(b.exec.config().motor_start_timeout_s / 0.005).margin(2));
  CHECK(b.exec.phase() == FlightPhase::disarmed);
  MissionEvent e;
  bool reason = false;
  while (b.exec.pop_event(e)) reason |= e.kind == EventKind::failsafe && (e.reasons & kMotorsDidNotStart) != 0;
  CHECK(reason);
}

TEST_CASE("executive: preflight refuses while the pilot's serial switch is off") {
  Bench b;
  b.health.serial_enabled = false;
  CHECK_THAT(refusal(b.exec.start(simple_mission(), b.now, b.est, b.health)), Contains("serial switch is off"));
  CHECK(b.exec.phase() == FlightPhase::idle);
}

TEST_CASE("executive: the pilot's switch in the air stops commanding, back on it holds, resume goes on climbing") {
  Bench b;
  take_off(b);
  count_events(b.exec, EventKind::pilot_took_over);
  b.health.serial_enabled = false;
  const auto& off = b.step();
  CHECK(off.phase == FlightPhase::pilot_control);
  CHECK_FALSE(off.commanding);
  CHECK(count_events(b.exec, EventKind::pilot_took_over) == 1);
  // The pilot flies it somewhere else; a failsafe does not fire meanwhile.
  b.est.position = Vector3d(3.0, 3.0, 1.6);
  b.est.position_sigma = 2.0;
  for (int i = 0; i < 100; ++i) CHECK_FALSE(b.step().commanding);
  CHECK(b.exec.latched_failsafe() == FailsafeAction::none);
  b.est.position_sigma = 0.03;
  const char* why = nullptr;
  CHECK_FALSE(b.exec.resume(b.now, b.est, &why));
  CHECK_THAT(std::string(why), Contains("still off"));
  // Switch back: it holds where the pilot left it until resume().
  b.health.serial_enabled = true;
  for (int i = 0; i < 200; ++i) {
    const auto& hold = b.step();
    REQUIRE(hold.phase == FlightPhase::pilot_control);
    CHECK(hold.commanding);
    CHECK(hold.setpoint.motors_on);
    CHECK((hold.reference.position - Vector3d(3.0, 3.0, 1.6)).norm() < 1e-6);
  }
  REQUIRE(b.exec.resume(b.now, b.est));
  // It was interrupted while taking off: it climbs again to the take-off height from where it is.
  CHECK(b.exec.phase() == FlightPhase::taking_off);
  CHECK(b.exec.waypoint_index() == -1);
  int steps = 0;
  while (b.step().phase == FlightPhase::taking_off && steps < 2000) ++steps;
  CHECK(b.exec.phase() == FlightPhase::to_waypoint);  // at the take-off height: on to the first waypoint
  CHECK(b.exec.waypoint_index() == 0);
}

TEST_CASE("executive: the pilot's switch off on the floor abandons the take-off") {
  Bench b;
  REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
  b.step();
  b.health.serial_enabled = false;
  CHECK(b.step().phase == FlightPhase::disarmed);
  CHECK_FALSE(b.exec.armed());
}

TEST_CASE("executive: the pilot lands and stops the motors: the flight ends disarmed") {
  Bench b;
  take_off(b);
  b.health.serial_enabled = false;
  b.step();
  b.est.position.z() = 0.0;
  b.health.motors_running = false;
  CHECK(b.step().phase == FlightPhase::disarmed);
}

TEST_CASE("executive: a land request lands from the air, disarms on the floor, and waits for resume under the pilot") {
  SECTION("in the air") {
    Bench b;
    take_off(b);
    REQUIRE(b.exec.request_land(b.now, b.est));
    CHECK(b.exec.phase() == FlightPhase::landing);
    CHECK_FALSE(b.exec.request_land(b.now, b.est));  // already landing
  }
  SECTION("armed on the floor") {
    Bench b;
    REQUIRE(b.exec.start(simple_mission(), b.now, b.est, b.health).ok());
    b.step();
    REQUIRE(b.exec.request_land(b.now, b.est));
    CHECK(b.exec.phase() == FlightPhase::disarmed);
  }
  SECTION("idle") {
    Bench b;
    CHECK_FALSE(b.exec.request_land(b.now, b.est));
  }
  SECTION("under the pilot") {
    Bench b;
    take_off(b);
    b.health.serial_enabled = false;
    b.step();
    REQUIRE(b.exec.request_land(b.now, b.est));
    CHECK(b.exec.phase() == FlightPhase::pilot_control);
    b.health.serial_enabled = true;
    b.step();
    REQUIRE(b.exec.resume(b.now, b.est));
    CHECK(b.exec.phase() == FlightPhase::landing);
  }
}

TEST_CASE("executive: a blind descent whose position comes back lands under control, and descends blind again if it goes") {
  Bench b;
  take_off(b);
  b.est.position_valid = false;  // position lost -> descend blind
  b.step();
  REQUIRE(b.exec.phase() == FlightPhase::descend_blind);
  MissionEvent e;
  while (b.exec.pop_event(e)) {
  }
  // Back for less than blind_recover_s: still blind.
  b.est.position_valid = true;
  const int short_steps = static_cast<int>(0.5 * b.exec.config().blind_recover_s / 0.005);
  for (int i = 0; i < short_steps; ++i) b.step();
  CHECK(b.exec.phase() == FlightPhase::descend_blind);
  b.est.position_valid = false;
  b.step();
  b.est.position_valid = true;
  for (int i = 0; i < short_steps; ++i) b.step();
  CHECK(b.exec.phase() == FlightPhase::descend_blind);  // the flicker restarted the count
  // Back for blind_recover_s: a controlled landing where it is.
  const int steps = static_cast<int>(b.exec.config().blind_recover_s / 0.005) + 2;
  for (int i = 0; i < steps && b.exec.phase() == FlightPhase::descend_blind; ++i) b.step();
  REQUIRE(b.exec.phase() == FlightPhase::failsafe_land);
  int land_here = 0;
  while (b.exec.pop_event(e)) land_here += e.kind == EventKind::failsafe && e.action == FailsafeAction::land_here;
  CHECK(land_here == 1);
  CHECK(b.exec.latched_failsafe() == FailsafeAction::descend_blind);  // the flight's most severe action
  // The landing holds where the vehicle is and then descends.
  const Vector3d here = b.est.position;
  for (int i = 0; i < 400; ++i) b.step();
  const ExecutiveOutput& out = b.step();
  CHECK(out.phase == FlightPhase::failsafe_land);
  CHECK((out.reference.position.head<2>() - here.head<2>()).norm() < 0.05);
  CHECK(out.reference.velocity.z() < 0);
  // Lost again: blind again.
  b.est.position_valid = false;
  b.step();
  CHECK(b.exec.phase() == FlightPhase::descend_blind);
}

TEST_CASE("executive: with blind_recover_s = 0 a blind descent stays blind") {
  ExecutiveConfig c;
  c.blind_recover_s = 0;
  Bench b(c);
  take_off(b);
  b.est.position_valid = false;
  b.step();
  b.est.position_valid = true;
  for (int i = 0; i < 600; ++i) b.step();
  CHECK(b.exec.phase() == FlightPhase::descend_blind);
}

TEST_CASE("executive: the operator's hold brakes where the vehicle is, keeps the phase, and resume flies on") {
  Bench b;
  take_off(b);
  b.est.position.z() = 1.5;
  b.est.height = 1.5;
  int steps = 0;
  while (b.step().phase != FlightPhase::to_waypoint && steps++ < 4000) {
  }
  REQUIRE(b.exec.phase() == FlightPhase::to_waypoint);
  for (int i = 0; i < 100; ++i) b.step();  // under way to waypoint 0
  count_events(b.exec, EventKind::hold_requested);
  REQUIRE(b.exec.request_hold(b.now, b.est));
  CHECK(b.exec.paused());
  CHECK_FALSE(b.exec.request_hold(b.now, b.est));  // held already
  CHECK(count_events(b.exec, EventKind::hold_requested) == 1);
  // The vehicle sits where it braked: the reference stops and stays, the phase with it.
  for (int i = 0; i < 400; ++i) b.step();
  const Vector3d held = b.step().reference.position;
  for (int i = 0; i < 400; ++i) {
    const auto& o = b.step();
    REQUIRE(o.phase == FlightPhase::to_waypoint);
    CHECK((o.reference.position - held).norm() < 1e-9);
  }
  // Even at the waypoint itself, a paused executive does not move on.
  b.est.position = Vector3d(4, 4, 2);
  for (int i = 0; i < 200; ++i) CHECK(b.step().phase == FlightPhase::to_waypoint);
  REQUIRE(b.exec.resume(b.now, b.est));
  CHECK_FALSE(b.exec.paused());
  steps = 0;
  while (b.step().phase == FlightPhase::to_waypoint && steps++ < 4000) {
  }
  CHECK(b.exec.phase() == FlightPhase::at_waypoint);  // it went on and reached waypoint 0
  CHECK(b.exec.waypoint_index() == 0);
}

TEST_CASE("executive: a hold is refused on the floor, while landing, and resume is refused when nothing is held") {
  Bench b;
  CHECK_FALSE(b.exec.request_hold(b.now, b.est));  // idle
  take_off(b);
  REQUIRE(b.exec.request_land(b.now, b.est));
  CHECK_FALSE(b.exec.request_hold(b.now, b.est));  // landing
  const char* why = nullptr;
  CHECK_FALSE(b.exec.resume(b.now, b.est, &why));
  CHECK_THAT(std::string(why), Contains("neither held"));
}

TEST_CASE("executive: blown off the landing point in the last metre, the descent stops until the vehicle is back over it") {
  Bench b;
  climb_to(b, 1.3);
  const Vector3d point = b.est.position;
  REQUIRE(b.exec.request_land(b.now, b.est));
  const ExecutiveConfig& c = b.exec.config();
  // The vehicle follows the reference down, over the point, to 0.6 m.
  const ExecutiveOutput* out = &descend_to(b, 0.6);
  REQUIRE(out->phase == FlightPhase::landing);
  REQUIRE(out->reference.velocity.z() == Approx(-c.land_speed_low));
  CHECK((out->reference.position.head<2>() - point.head<2>()).norm() < 1e-9);

  // A gust: 10 cm off. The reference stops descending (and keeps the point).
  b.est.position.x() += 0.10;
  for (int i = 0; i < 200; ++i) out = &b.step();  // 1 s
  CHECK(out->reference.velocity.z() == Approx(0.0).margin(1e-9));
  const double stopped_at = out->reference.position.z();
  for (int i = 0; i < 200; ++i) out = &b.step();
  CHECK(out->reference.position.z() == Approx(stopped_at).margin(1e-9));
  CHECK((out->reference.position.head<2>() - point.head<2>()).norm() < 1e-9);

  // Still 4 cm off (between back and off): it waits; at 2 cm it descends again.
  b.est.position.x() = point.x() + 0.04;
  for (int i = 0; i < 100; ++i) out = &b.step();
  CHECK(out->reference.velocity.z() == Approx(0.0).margin(1e-9));
  b.est.position.x() = point.x() + 0.02;
  for (int i = 0; i < 200; ++i) out = &b.step();
  CHECK(out->reference.velocity.z() == Approx(-c.land_speed_low));
  CHECK(out->reference.position.z() < stopped_at - 0.1);
}

TEST_CASE("executive: a landing point the vehicle cannot get back to delays the descent by land_align_max_s, not for ever") {
  Bench b;
  climb_to(b, 1.3);
  REQUIRE(b.exec.request_land(b.now, b.est));
  const ExecutiveConfig& c = b.exec.config();
  const ExecutiveOutput* out = &descend_to(b, 0.6);
  b.est.position.y() += 0.5;  // a steady wind it cannot beat
  const double off_at = out->reference.position.z();
  const int steps = static_cast<int>(c.land_align_max_s / 0.005);
  for (int i = 0; i < steps - 10; ++i) out = &b.step();
  CHECK(out->reference.velocity.z() == Approx(0.0).margin(1e-9));
  CHECK(out->reference.position.z() > off_at - 0.05);  // stopped, less the braking ramp
  for (int i = 0; i < 400; ++i) out = &b.step();
  CHECK(out->reference.velocity.z() == Approx(-c.land_speed_low));
  CHECK(out->phase == FlightPhase::landing);
}

TEST_CASE("executive: a capture waits until the vehicle is level over the waypoint, and is taken tilted only at the hold's end") {
  for (const bool level_later : {true, false}) {
    Bench b;
    climb_to(b, 1.3);
    const Waypoint w = simple_mission().waypoints[0];
    REQUIRE(w.capture);
    // The vehicle follows the reference to the waypoint, rolled 6 degrees
    // (still braking against a push) when it gets there.
    b.est.roll = 0.10;
    int captures = 0;
    const ExecutiveOutput* out = &b.step();
    for (int i = 0; i < 8000 && (out->phase != FlightPhase::at_waypoint || out->reference.velocity.norm() > 1e-6); ++i) {
      b.est.position = out->reference.position;
      b.est.height = b.est.position.z();
      out = &b.step();
      captures += count_events(b.exec, EventKind::capture_request);
    }
    REQUIRE(out->phase == FlightPhase::at_waypoint);
    CHECK((b.est.position - Vector3d(w.x, w.y, w.z)).norm() < 0.01);
    for (int k = 0; k < 300; ++k) b.step();  // 1.5 s more, beyond the waypoint's hold
    captures += count_events(b.exec, EventKind::capture_request);
    REQUIRE(b.exec.phase() == FlightPhase::at_waypoint);
    CHECK(captures == 0);
    if (level_later) {
      b.est.roll = 0.01;
      b.step();
      CHECK(count_events(b.exec, EventKind::capture_request) == 1);
    } else {
      // Never level: taken at hold_s + 5 s anyway, tagged with that pose.
      for (int k = 0; k < 1000; ++k) captures += count_events(b.exec, EventKind::capture_request), b.step();
      captures += count_events(b.exec, EventKind::capture_request);
      CHECK(captures == 1);
    }
  }
}

// --- The ground station's arm, take-off, hold, mission start, disarm ---------

namespace {
// arm_standby() and the motor start: ArmedIdle.
void arm_idle(Bench& b) {
  REQUIRE(b.exec.arm_standby(b.now, b.est, b.health));
  for (int i = 0; i < 1000 && b.exec.phase() == FlightPhase::arming; ++i) b.step();
  REQUIRE(b.exec.phase() == FlightPhase::armed_idle);
}
// From ArmedIdle, takeoff(h) with the estimate following the reference up, until Holding.
void take_off_and_hold(Bench& b, double h) {
  REQUIRE(b.exec.takeoff(b.now, b.est, h));
  REQUIRE(b.exec.phase() == FlightPhase::taking_off);
  for (int i = 0; i < 6000 && b.exec.phase() == FlightPhase::taking_off; ++i) {
    const ExecutiveOutput& out = b.step();
    b.est.position = out.reference.position;
    b.est.height = out.reference.position.z();
  }
  REQUIRE(b.exec.phase() == FlightPhase::holding);
}
}  // namespace

TEST_CASE("executive: arm_standby idles the motors on the floor without climbing, then disarms after armed_idle_timeout_s") {
  Bench b;
  const ExecutiveConfig& c = b.exec.config();
  const hal::TimeNs t0 = b.now;
  arm_idle(b);
  CHECK(b.exec.armed());
  CHECK(hal::to_seconds(b.now - t0) == Approx(c.arming_s).margin(0.02));
  count_events(b.exec, EventKind::idle_timeout);
  // Idle thrust, no take-off, for the whole timeout.
  const hal::TimeNs idle_from = b.now;
  int steps = 0;
  while (b.exec.phase() == FlightPhase::armed_idle && steps++ < 10000) {
    const ExecutiveOutput& out = b.step();
    if (out.phase != FlightPhase::armed_idle) break;
    REQUIRE(out.setpoint.motors_on);
    REQUIRE(out.setpoint.thrust == Approx(c.idle_thrust));
  }
  CHECK(b.exec.phase() == FlightPhase::disarmed);
  CHECK_FALSE(b.exec.armed());
  CHECK(hal::to_seconds(b.now - idle_from) == Approx(c.armed_idle_timeout_s).margin(0.02));
  CHECK(count_events(b.exec, EventKind::idle_timeout) == 1);
  CHECK_FALSE(b.step().setpoint.motors_on);
}

TEST_CASE("executive: arm_standby needs no mission but refuses when a preflight check fails") {
  Bench b;
  CHECK_FALSE(b.exec.arm(b.now, b.est, b.health));  // arm() flies a mission: it needs one
  CHECK(b.exec.refusal_kind() == Refusal::not_now);
  b.est.position_valid = false;
  CHECK_FALSE(b.exec.arm_standby(b.now, b.est, b.health));
  CHECK(b.exec.refusal_kind() == Refusal::preflight);
  CHECK_THAT(std::string(b.exec.refusal()), Contains("preflight"));
  CHECK(b.exec.phase() == FlightPhase::idle);
  b.est.position_valid = true;
  b.health.serial_enabled = false;
  CHECK_FALSE(b.exec.arm_standby(b.now, b.est, b.health));
  CHECK_THAT(std::string(b.exec.refusal()), Contains("serial switch"));
  b.health.serial_enabled = true;
  CHECK(b.exec.arm_standby(b.now, b.est, b.health));
  CHECK(b.exec.phase() == FlightPhase::arming);
  CHECK(b.exec.refusal_kind() == Refusal::none);
  CHECK_FALSE(b.exec.arm_standby(b.now, b.est, b.health));  // armed already
  CHECK(b.exec.refusal_kind() == Refusal::not_now);
}

TEST_CASE("executive: a failsafe while armed idle on the floor disarms") {
  Bench b;
  arm_idle(b);
  b.health.battery_voltage = 9.0;  // critical
  b.exec.step(b.now + kPeriod, b.est, b.health);
  CHECK(b.exec.phase() == FlightPhase::disarmed);
}

TEST_CASE("executive: a take-off climbs over the floor point to its height and holds there") {
  Bench b;
  arm_idle(b);
  const Vector3d floor_point = b.est.position;
  take_off_and_hold(b, 2.0);
  for (int i = 0; i < 2000; ++i) {  // 10 s: no timeout, no drift
    const ExecutiveOutput& out = b.step();
    REQUIRE(out.phase == FlightPhase::holding);
    REQUIRE(out.setpoint.motors_on);
  }
  const ExecutiveOutput& out = b.step();
  CHECK(out.reference.position.z() == Approx(2.0).margin(1e-6));
  CHECK((out.reference.position.head<2>() - floor_point.head<2>()).norm() < 1e-9);
  CHECK(b.exec.airborne());
  CHECK(b.exec.waypoint_index() == -1);
}

TEST_CASE("executive: a take-off without a height climbs to the mission's or else the default height") {
  SECTION("no mission: default_takeoff_height") {
    ExecutiveConfig c;
    c.default_takeoff_height = 1.2;
    Bench b(c);
    arm_idle(b);
    take_off_and_hold(b, std::nan(""));
    CHECK(b.step().reference.position.z() == Approx(1.2).margin(1e-6));
  }
  SECTION("a loaded mission: its take-off height") {
    Bench b;
    REQUIRE(b.exec.load(simple_mission()).ok());
    arm_idle(b);
    take_off_and_hold(b, std::nan(""));
    CHECK(b.step().reference.position.z() == Approx(simple_mission().takeoff_height).margin(1e-6));
  }
}

TEST_CASE("executive: a take-off is refused unless armed idle and outside the limits") {
  Bench b;
  CHECK_FALSE(b.exec.takeoff(b.now, b.est, 1.5));  // not armed
  CHECK(b.exec.refusal_kind() == Refusal::not_now);
  REQUIRE(b.exec.arm_standby(b.now, b.est, b.health));
  CHECK_FALSE(b.exec.takeoff(b.now, b.est, 1.5));  // the motors are still starting
  CHECK(b.exec.refusal_kind() == Refusal::not_now);
  CHECK_THAT(std::string(b.exec.refusal()), Contains("still arming"));
  for (int i = 0; i < 1000 && b.exec.phase() == FlightPhase::arming; ++i) b.step();
  REQUIRE(b.exec.phase() == FlightPhase::armed_idle);
  CHECK_FALSE(b.exec.takeoff(b.now, b.est, 0.2));  // below min_height
  CHECK(b.exec.refusal_kind() == Refusal::invalid);
  CHECK_FALSE(b.exec.takeoff(b.now, b.est, 100.0));  // above the fence
  CHECK(b.exec.refusal_kind() == Refusal::invalid);
  CHECK_THAT(std::string(b.exec.refusal()), Contains("geofence"));
  CHECK(b.exec.phase() == FlightPhase::armed_idle);
  take_off_and_hold(b, 1.5);
  CHECK_FALSE(b.exec.takeoff(b.now, b.est, 2.0));  // in the air already
  CHECK(b.exec.refusal_kind() == Refusal::not_now);
}

TEST_CASE("executive: mission start from the take-off hold flies the mission from its first waypoint") {
  Bench b;
  arm_idle(b);
  take_off_and_hold(b, 1.5);
  CHECK_FALSE(b.exec.start_mission(b.now, b.est, b.health));  // nothing loaded
  CHECK(b.exec.refusal_kind() == Refusal::not_now);
  CHECK(b.exec.phase() == FlightPhase::holding);
  REQUIRE_FALSE(b.exec.adopt(nullptr));  // armed: the mission cannot change now
  // A mission loaded before the arm is what the start flies.
  Bench b2;
  REQUIRE(b2.exec.load(simple_mission()).ok());
  arm_idle(b2);
  take_off_and_hold(b2, 1.5);
  REQUIRE(b2.exec.set_current(1, b2.now, b2.est));  // from the hold, start at waypoint 1
  REQUIRE(b2.exec.start_mission(b2.now, b2.est, b2.health));
  CHECK(b2.exec.phase() == FlightPhase::to_waypoint);
  CHECK(b2.exec.waypoint_index() == 1);
  CHECK_FALSE(b2.exec.start_mission(b2.now, b2.est, b2.health));  // flying it already
  CHECK(b2.exec.refusal_kind() == Refusal::not_now);
}

TEST_CASE("executive: mission start from armed idle takes off to the mission's height and flies it") {
  Bench b;
  REQUIRE(b.exec.load(simple_mission()).ok());
  arm_idle(b);
  REQUIRE(b.exec.start_mission(b.now, b.est, b.health));
  CHECK(b.exec.phase() == FlightPhase::taking_off);
  for (int i = 0; i < 6000 && b.exec.phase() == FlightPhase::taking_off; ++i) {
    const ExecutiveOutput& out = b.step();
    b.est.position = out.reference.position;
    b.est.height = out.reference.position.z();
  }
  CHECK(b.exec.phase() == FlightPhase::to_waypoint);  // not Holding: the mission goes on
  CHECK(b.exec.waypoint_index() == 0);
  CHECK(b.est.position.z() == Approx(simple_mission().takeoff_height).margin(0.05));
}

TEST_CASE("executive: mission start from the floor still arms and takes off by itself") {
  Bench b;
  REQUIRE(b.exec.load(simple_mission()).ok());
  REQUIRE(b.exec.start_mission(b.now, b.est, b.health));
  CHECK(b.exec.phase() == FlightPhase::arming);
  for (int i = 0; i < 1000 && b.exec.phase() == FlightPhase::arming; ++i) b.step();
  CHECK(b.exec.phase() == FlightPhase::taking_off);  // no ArmedIdle stop
}

TEST_CASE("executive: land from the take-off hold lands and disarms on touchdown") {
  Bench b;
  arm_idle(b);
  take_off_and_hold(b, 1.5);
  REQUIRE(b.exec.request_land(b.now, b.est));
  CHECK(b.exec.phase() == FlightPhase::landing);
  const ExecutiveOutput* out = &b.step();
  for (int i = 0; i < 8000 && out->phase == FlightPhase::landing; ++i) {
    b.est.position.z() = b.est.height = std::max(0.0, out->reference.position.z());
    out = &b.step();
  }
  CHECK(out->phase == FlightPhase::disarmed);
}

TEST_CASE("executive: disarm on the floor is at once, in the air only when forced") {
  SECTION("armed idle") {
    Bench b;
    CHECK_FALSE(b.exec.request_disarm(b.now, b.est, false));  // not armed
    CHECK(b.exec.refusal_kind() == Refusal::not_now);
    arm_idle(b);
    REQUIRE(b.exec.request_disarm(b.now, b.est, false));
    CHECK(b.exec.phase() == FlightPhase::disarmed);
    CHECK_FALSE(b.step().setpoint.motors_on);
  }
  SECTION("holding in the air") {
    Bench b;
    arm_idle(b);
    take_off_and_hold(b, 1.5);
    count_events(b.exec, EventKind::disarm_requested);
    CHECK_FALSE(b.exec.request_disarm(b.now, b.est, false));
    CHECK(b.exec.refusal_kind() == Refusal::in_air);
    CHECK_THAT(std::string(b.exec.refusal()), Contains("21196"));
    CHECK(b.step().phase == FlightPhase::holding);
    REQUIRE(b.exec.request_disarm(b.now, b.est, true));
    CHECK(b.exec.phase() == FlightPhase::disarmed);
    CHECK_FALSE(b.step().setpoint.motors_on);
    MissionEvent e;
    bool seen = false;
    while (b.exec.pop_event(e)) {
      if (e.kind != EventKind::disarm_requested) continue;
      seen = true;
      CHECK(e.action == FailsafeAction::disarm);  // forced in the air: the motors stop
    }
    CHECK(seen);
  }
  SECTION("the safety pilot flies") {
    Bench b;
    arm_idle(b);
    take_off_and_hold(b, 1.5);
    b.health.serial_enabled = false;
    b.step();
    REQUIRE(b.exec.phase() == FlightPhase::pilot_control);
    CHECK_FALSE(b.exec.request_disarm(b.now, b.est, true));
    CHECK(b.exec.refusal_kind() == Refusal::not_now);
  }
}

TEST_CASE("executive: a failsafe hold from the take-off hold holds and then lands") {
  Bench b;
  arm_idle(b);
  take_off_and_hold(b, 1.5);
  b.health.last_base_ns = 0;  // the base station goes silent
  hal::TimeNs t = b.now;
  for (int i = 0; i < 4000 && b.exec.phase() == FlightPhase::holding; ++i) {
    t += kPeriod;
    b.now = t;
    b.est.stamp = t;
    b.health.last_height_ns = b.health.last_autopilot_ns = t;
    b.exec.step(t, b.est, b.health);
  }
  CHECK(b.exec.phase() == FlightPhase::failsafe_hold);
}
