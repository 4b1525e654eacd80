// Closed-loop flights: the mission executive and position controller fly the
// simulated Pelican in a 20 x 15 x 12 m hold, on simulated truth plus noise.
// Every failsafe is triggered in flight; each flight must end safe: on the
// floor, disarmed, motors off, no wall or ceiling touched.
#include <catch2/catch.hpp>
#include <cmath>

#include "firmware/attitude_command.hpp"
#include "firmware/sim/sim_description.hpp"
#include "firmware/sim/sim_flight.hpp"
#include "hal/kit/angles.hpp"

using namespace control;
using firmware::sim::Fault;
using firmware::sim::FlightResult;
using firmware::sim::SimFlightConfig;
using Catch::Matchers::Contains;

namespace {
Mission survey() {
  Mission m;
  m.takeoff_height = 1.5;
  m.speed = 1.0;
  m.waypoints = {
      {4.0, 2.5, 2.0, 0.0, 2, true},   {10.0, 2.5, 2.0, 0.0, 2, true},  {16.0, 2.5, 4.0, 1.57, 2, true},
      {16.0, 10.0, 4.0, 1.57, 2, true}, {10.0, 12.0, 3.0, 3.14, 1, false}, {4.0, 8.0, 1.5, -1.57, 2, true},
  };
  return m;
}

// A mission long enough that a fault at 12 s happens in mid-flight.
Mission long_leg() {
  Mission m;
  m.takeoff_height = 2.0;
  m.waypoints = {{12.0, 7.0, 3.0, 0.0, 1, false}, {4.0, 7.0, 3.0, 0.0, 1, false}};
  return m;
}

void check_ended_safe(const FlightResult& r) {
  INFO("final phase " << to_string(r.final_phase) << ", duration " << r.duration_s << " s");
  CHECK(r.start.ok());
  CHECK(r.reached_end);
  CHECK(r.final_phase == FlightPhase::disarmed);
  CHECK(r.landed);
  CHECK(r.wall_collisions == 0);
}

bool has_event(const FlightResult& r, EventKind k) {
  for (const auto& e : r.events) {
    if (e.kind == k) return true;
  }
  return false;
}

SimFlightConfig with_fault(Fault::Kind k, double at_s, double value = 0) {
  SimFlightConfig c = firmware::sim::default_config();
  Fault f;
  f.kind = k;
  f.at_s = at_s;
  f.value = value;
  c.faults.push_back(f);
  return c;
}
}  // namespace

TEST_CASE("flight: take-off, a waypoint mission through the hold with captures, landing - within bounds") {
  const Mission m = survey();
  const FlightResult r = firmware::sim::fly(m, firmware::sim::default_config());
  check_ended_safe(r);
  CHECK(r.collisions == 0);
  CHECK(r.max_floor_impact < 0.5);
  CHECK(r.latched == FailsafeAction::none);
  REQUIRE(r.waypoint_error_max.size() == m.waypoints.size());
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    INFO("waypoint " << i);
    CHECK(r.waypoint_error_max[i] >= 0);  // it was held
    CHECK(r.waypoint_error_max[i] < 0.1);
  }
  CHECK(r.tracking_rms < 0.05);
  CHECK(r.tracking_max < 0.12);
  // One pose-tagged capture per capture waypoint, each close to its waypoint.
  int captures = 0;
  for (const auto& e : r.events) {
    if (e.kind != EventKind::capture_request) continue;
    ++captures;
    REQUIRE(e.waypoint >= 0);
    CHECK(m.waypoints[static_cast<std::size_t>(e.waypoint)].capture);
    CHECK(e.error.norm() < 0.15);
    CHECK(e.yaw == Approx(hal::kit::wrap_angle(m.waypoints[static_cast<std::size_t>(e.waypoint)].yaw)).margin(0.1));
  }
  CHECK(captures == 5);
  // Landing ends near the last waypoint's x, y.
  const auto& last = r.samples.back().truth;
  CHECK(std::hypot(last.x() - 4.0, last.y() - 8.0) < 0.3);
}

TEST_CASE("flight: the same mission in wind, turbulence and gusts stays within wider bounds") {
  SimFlightConfig c = firmware::sim::default_config();
  auto& d = c.vehicle.disturbance;
  d.mean_wind = Eigen::Vector3d(1.0, 0, 0);
  d.turbulence_sigma = 0.5;
  d.gusts[0] = {20.0, 4.0, Eigen::Vector3d(0, 2.5, 0)};
  d.gust_count = 1;
  c.seed = 11;
  const Mission m = survey();
  const FlightResult r = firmware::sim::fly(m, c);
  check_ended_safe(r);
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    INFO("waypoint " << i);
    CHECK(r.waypoint_error_max[i] >= 0);
    CHECK(r.waypoint_error_max[i] < 0.3);
  }
  CHECK(r.tracking_max < 0.45);
}

TEST_CASE("flight: a bad mission is rejected before take-off, naming the item, and nothing flies") {
  Mission m = survey();
  m.waypoints[3].z = 11.8;  // under the ceiling, but inside its margin
  const FlightResult r = firmware::sim::fly(m, firmware::sim::default_config());
  REQUIRE_FALSE(r.start.ok());
  CHECK_THAT(r.start.error().message(), Contains("mission rejected: waypoint 3: field 'z'"));
  CHECK(r.samples.empty());
  CHECK(r.control_cycles == 0);
}

TEST_CASE("flight: a setpoint survives the wire and the simulated ARM7's decoding, with the description's signs") {
  const SimFlightConfig c = firmware::sim::default_config();
  const drivers::asctec::CommandScale& s = c.command_scale;
  REQUIRE(s.angle_units_per_rad > 0);  // from firmware/vehicles/pelican.yaml
  msg::AttitudeThrustSetpoint sp;
  sp.roll = 0.1;
  sp.pitch = -0.2;
  sp.yaw_rate = 0.5;
  sp.thrust = 0.55;
  sp.motors_on = true;
  const drivers::asctec::CtrlInput w = drivers::asctec::to_ctrl_input(firmware::attitude_command(sp), s);
  // On the wire: sign * value * units, rounded (pelican.yaml: roll negated).
  CHECK(w.roll == std::lround(s.roll_sign * 0.1 * s.angle_units_per_rad));
  CHECK(w.roll < 0);
  CHECK(w.pitch == std::lround(s.pitch_sign * -0.2 * s.angle_units_per_rad));
  CHECK(w.yaw == std::lround(s.yaw_rate_sign * 0.5 * s.yaw_rate_units_per_rad_s));
  CHECK(w.thrust == std::lround(0.55 * s.thrust_units_at_full));
  CHECK(w.ctrl == 0x0F);
  const hal::sim::AttitudeTargets back = firmware::sim::simulated_arm7_reads(w, s);
  CHECK(back.roll == Approx(sp.roll).margin(0.5 / s.angle_units_per_rad));
  CHECK(back.pitch == Approx(sp.pitch).margin(0.5 / s.angle_units_per_rad));
  CHECK(back.yaw_rate == Approx(sp.yaw_rate).margin(0.5 / s.yaw_rate_units_per_rad_s));
  CHECK(back.thrust == Approx(sp.thrust).margin(0.5 / s.thrust_units_at_full));
  CHECK(back.thrust_enabled);
  // Motors off: neutral sticks and no thrust, and the ARM7 keeps the motors off.
  sp.motors_on = false;
  const hal::sim::AttitudeTargets off =
      firmware::sim::simulated_arm7_reads(drivers::asctec::to_ctrl_input(firmware::attitude_command(sp), s), s);
  CHECK(off.thrust == 0.0);
  CHECK(off.roll == 0.0);
  CHECK(off.yaw_rate == 0.0);
}

TEST_CASE("flight: deterministic for a seed") {
  SimFlightConfig c = firmware::sim::default_config();
  c.vehicle.disturbance.turbulence_sigma = 0.4;
  c.seed = 5;
  const Mission m = long_leg();
  const FlightResult a = firmware::sim::fly(m, c), b = firmware::sim::fly(m, c);
  REQUIRE(a.samples.size() == b.samples.size());
  CHECK(a.samples.back().truth == b.samples.back().truth);
  CHECK(a.tracking_rms == b.tracking_rms);
}

TEST_CASE("flight: an estimator reset in flight (1 m jump) does not jump the attitude command") {
  SimFlightConfig c = firmware::sim::default_config();
  Fault f;
  f.kind = Fault::Kind::estimator_jump;
  f.at_s = 10;
  f.jump = Eigen::Vector3d(1.0, -0.5, 0.2);
  c.faults.push_back(f);
  const FlightResult with_jump = firmware::sim::fly(long_leg(), c);
  check_ended_safe(with_jump);
  const FlightResult without = firmware::sim::fly(long_leg(), firmware::sim::default_config());
  // The largest cycle-to-cycle change of roll/pitch is that of a normal flight
  // (the trapezoid's acceleration corners, ~0.1 rad); an unannounced 1 m jump
  // would add kp * kv * 1 m / g = 0.3 rad.
  CHECK(with_jump.max_attitude_command_step < without.max_attitude_command_step + 0.02);
  // The mission still completed: both waypoints were reached and held.
  CHECK(with_jump.waypoint_error_max[0] >= 0);
  CHECK(with_jump.waypoint_error_max[1] >= 0);
}

TEST_CASE("failsafe in flight: position estimate lost -> descend blind on the laser height, landed") {
  const FlightResult r = firmware::sim::fly(long_leg(), with_fault(Fault::Kind::position_lost, 12));
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::descend_blind);
  CHECK((r.latched_reasons & kPositionLost) != 0);
  CHECK(r.max_floor_impact < 0.5);
  CHECK(has_event(r, EventKind::touchdown));
}

TEST_CASE("failsafe in flight: position and height both lost -> open-loop blind descent, landed") {
  SimFlightConfig c = with_fault(Fault::Kind::position_lost, 12);
  Fault h;
  h.kind = Fault::Kind::height_lost;
  h.at_s = 12;
  c.faults.push_back(h);
  const FlightResult r = firmware::sim::fly(long_leg(), c);
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::descend_blind);
  CHECK(r.latched_reasons == (kPositionLost | kHeightLost));
  CHECK(r.max_floor_impact < 1.5);
}

TEST_CASE("failsafe in flight: position estimate degraded -> land here") {
  const FlightResult r = firmware::sim::fly(long_leg(), with_fault(Fault::Kind::position_degraded, 12, 0.8));
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::land_here);
  CHECK(r.latched_reasons == kPositionDegraded);
  CHECK(r.max_floor_impact < 0.5);
  // It landed where it was, not at a waypoint: on the way from x = 2 to 12.
  const auto& p = r.samples.back().truth;
  CHECK(p.x() > 4.5);
  CHECK(p.x() < 11.5);
}

TEST_CASE("failsafe in flight: laser height lost -> land here on the position estimate") {
  const FlightResult r = firmware::sim::fly(long_leg(), with_fault(Fault::Kind::height_lost, 12));
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::land_here);
  CHECK(r.latched_reasons == kHeightLost);
  CHECK(r.max_floor_impact < 0.5);
}

TEST_CASE("failsafe in flight: autopilot link lost -> we disarm, the ARM7 lands by itself") {
  const FlightResult r = firmware::sim::fly(long_leg(), with_fault(Fault::Kind::autopilot_link_lost, 12));
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::disarm);
  CHECK(r.latched_reasons == kAutopilotLinkLost);
  CHECK(r.max_floor_impact < 0.8);
}

TEST_CASE("failsafe in flight: battery low warns and the mission completes, critical lands here") {
  SECTION("low") {
    const FlightResult r = firmware::sim::fly(long_leg(), with_fault(Fault::Kind::battery_drain, 12, 0.3));
    check_ended_safe(r);
    CHECK(r.latched == FailsafeAction::warn);
    CHECK((r.latched_reasons & kBatteryLow) != 0);
    CHECK(has_event(r, EventKind::warning));
    CHECK(r.waypoint_error_max[1] >= 0);  // the last waypoint was still flown
  }
  SECTION("critical") {
    const FlightResult r = firmware::sim::fly(long_leg(), with_fault(Fault::Kind::battery_drain, 12, 0.05));
    check_ended_safe(r);
    CHECK(r.latched == FailsafeAction::land_here);
    CHECK((r.latched_reasons & kBatteryCritical) != 0);
    CHECK(r.waypoint_error_max[1] < 0);  // never got there
  }
}

TEST_CASE("failsafe in flight: base-station link lost -> warn, hold, then land here") {
  const FlightResult r = firmware::sim::fly(long_leg(), with_fault(Fault::Kind::base_link_lost, 8));
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::land_here);
  CHECK(r.latched_reasons == kBaseLinkLost);
  bool held = false;
  for (const auto& e : r.events) held |= e.kind == EventKind::phase_changed && e.phase == FlightPhase::failsafe_hold;
  CHECK(held);
}

TEST_CASE("failsafe in flight: a gust pushing toward a wall trips the geofence -> hold, then land, no wall hit") {
  SimFlightConfig c = firmware::sim::default_config();
  auto& d = c.vehicle.disturbance;
  d.gusts[0] = {27.0, 6.0, Eigen::Vector3d(8.0, 0, 0)};  // while holding at the waypoint
  d.gust_count = 1;
  Mission m;
  m.takeoff_height = 2.0;
  m.waypoints = {{18.7, 7.0, 3.0, 0.0, 20, false}};  // as close to the x-max wall as validation allows
  const FlightResult r = firmware::sim::fly(m, c);
  check_ended_safe(r);
  CHECK(r.latched >= FailsafeAction::hold);
  CHECK((r.latched_reasons & kGeofenceAhead) != 0);
  // Without the gust the same mission flies clean: arriving near the fence does not trip it.
  const FlightResult calm = firmware::sim::fly(m, firmware::sim::default_config());
  check_ended_safe(calm);
  CHECK(calm.latched == FailsafeAction::none);
}

TEST_CASE("flight: the example missions in firmware/missions load, the good ones fly, the bad one is refused") {
  const auto json = load_mission_file(MAV_MISSIONS_DIR "/hold_survey.json");
  const auto plan = load_mission_file(MAV_MISSIONS_DIR "/hold_survey.plan");
  const auto bad = load_mission_file(MAV_MISSIONS_DIR "/bad_outside_hold.json");
  INFO(hal::kit::error_text(json) << " / " << hal::kit::error_text(plan) << " / " << hal::kit::error_text(bad));
  REQUIRE(json.ok());
  REQUIRE(plan.ok());
  REQUIRE(bad.ok());  // well-formed; validation refuses it
  CHECK(json.value().waypoints.size() == 7);
  CHECK(plan.value().waypoints.size() == 4);
  const FlightResult r = firmware::sim::fly(plan.value(), firmware::sim::default_config());
  check_ended_safe(r);
  CHECK(r.captures == 3);
  const FlightResult refused = firmware::sim::fly(bad.value(), firmware::sim::default_config());
  REQUIRE_FALSE(refused.start.ok());
  CHECK_THAT(refused.start.error().message(), Contains("waypoint 1: field 'z'"));
  CHECK_FALSE(load_mission_file(MAV_MISSIONS_DIR "/no_such_file.json").ok());
}

TEST_CASE("flight: the motors start and stop with the ARM7's stick sequences, confirmed by the vehicle") {
  const FlightResult r = firmware::sim::fly(survey(), firmware::sim::default_config());
  check_ended_safe(r);
  CHECK(r.commander.starts == 1);
  CHECK(r.commander.stops == 1);
  CHECK(r.commander.start_failures == 0);
  CHECK(r.commander.stopped_under_us == 0);
}

TEST_CASE("flight: the safety pilot takes over mid-mission, hands back, and the operator resumes: mission completed") {
  const Mission m = long_leg();
  const FlightResult r = firmware::sim::fly(m, with_fault(Fault::Kind::pilot_takeover, 12.0, 6.0));
  check_ended_safe(r);
  CHECK(r.latched == FailsafeAction::none);
  CHECK(has_event(r, EventKind::pilot_took_over));
  CHECK(has_event(r, EventKind::pilot_released));
  CHECK(has_event(r, EventKind::resumed));
  // Every waypoint still reached and held after the interruption.
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    INFO("waypoint " << i);
    CHECK(r.waypoint_error_max[i] >= 0);
  }
  CHECK(r.commander.withheld_cycles >= 6 * 200 - 2);  // nothing sent while the switch was off
  CHECK(r.commander.starts == 1);  // no second start in the air
}
