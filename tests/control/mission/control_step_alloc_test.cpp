// Proves that the control step (mission executive + reference generator +
// position controller + failsafe + the low-level commander's motor
// sequences) and the simulated vehicle's step touch no
// heap after start-up, through a whole flight: take-off, waypoints with
// captures, a failsafe, landing. The global allocation functions of this
// program count every call.
#include <catch2/catch.hpp>
#include <limits>

#include "control/mission/mission_executive.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/support/control_rig.hpp"

TEST_CASE("a whole flight's control steps allocate nothing after start-up") {
  hal::sim::SimVehicleConfig vcfg;
  vcfg.disturbance.turbulence_sigma = 0.3;
  test_support::ControlRig rig(vcfg, 7);
  control::MissionExecutive& exec = rig.exec;
  control::Mission mission;
  mission.takeoff_height = 1.5;
  mission.waypoints.push_back({4, 3, 2, 0.5, 1, true});
  mission.waypoints.push_back({6, 3, 2.5, 0, 1, true});
  // The base station goes quiet after 14 s: warn, hold, and finally land here.
  rig.base_quiet_from = 15 * hal::kNsPerS;
  rig.start_clock();
  REQUIRE(exec.start(mission, rig.now, rig.est, rig.health).ok());  // may allocate (copies the mission)

  const test_support::AllocationCounter allocations;
  int captures = 0;
  bool saw_failsafe = false;
  control::MissionEvent e;
  for (int i = 0; i < 200 * 120 && exec.phase() != control::FlightPhase::disarmed; ++i) {
    rig.cycle();
    while (exec.pop_event(e)) {
      captures += e.kind == control::EventKind::capture_request;
      saw_failsafe |= e.kind == control::EventKind::failsafe;
    }
  }
  const std::size_t allocated = allocations.count();
  CHECK(allocated == 0);
  // The flight really exercised the paths.
  CHECK(exec.phase() == control::FlightPhase::disarmed);
  CHECK(captures >= 1);
  CHECK(saw_failsafe);
  CHECK(rig.commander.counters().starts == 1);
}

TEST_CASE("the control loop adopts an uploaded mission, clears it and sets the current waypoint without allocating") {
  control::ExecutiveConfig cfg;
  control::MissionExecutive exec(cfg);
  control::Mission small, big;  // built and validated elsewhere (the ground link's thread)
  small.waypoints.push_back({4, 3, 2, 0, 1, true});
  for (int i = 0; i < 200; ++i) big.waypoints.push_back({4.0 + 0.05 * i, 3, 2, 0, 0, false});
  REQUIRE(control::validate_mission(small, exec.limits()).ok());
  REQUIRE(control::validate_mission(big, exec.limits()).ok());
  control::Mission too_many;
  too_many.waypoints.resize(exec.limits().max_waypoints + 1, {4, 3, 2, 0, 0, false});
  msg::VehicleEstimate est;
  bool ok_small = false, ok_big = false, ok_clear = false, ok_current = false, ok_too_many = true;
  std::size_t allocated = 0;
  {
    const test_support::AllocationCounter allocations;
    ok_small = exec.adopt(&small);
    ok_big = exec.adopt(&big);
    ok_current = exec.set_current(150, hal::kNsPerS, est);
    ok_too_many = exec.adopt(&too_many);  // would not fit the reserved storage: refused, not grown
    ok_clear = exec.adopt(nullptr);
    allocated = allocations.count();
  }
  CHECK(allocated == 0);
  CHECK(ok_small);
  CHECK(ok_big);
  CHECK(ok_current);
  CHECK_FALSE(ok_too_many);
  CHECK(ok_clear);
  CHECK_FALSE(exec.loaded());
}

TEST_CASE("the ground station's arm, take-off, hold, mission start and landing allocate nothing in the control step") {
  test_support::ControlRig rig(hal::sim::SimVehicleConfig{}, 11);
  control::MissionExecutive& exec = rig.exec;
  const hal::TimeNs& now = rig.now;
  const msg::VehicleEstimate& est = rig.est;
  control::Mission mission;
  mission.takeoff_height = 1.5;
  mission.waypoints.push_back({3, 3, 1.5, 0, 0, false});
  REQUIRE(exec.load(mission).ok());  // may allocate (copies the mission)
  rig.start_clock();
  const control::HealthInputs& health = rig.health;
  const test_support::AllocationCounter allocations;
  REQUIRE(exec.arm_standby(now, est, health));
  bool took_off = false, started = false, landing = false, held = false;
  hal::TimeNs holding_since = -1;
  control::MissionEvent e;
  for (int i = 0; i < 200 * 90 && !(landing && exec.phase() == control::FlightPhase::disarmed); ++i) {
    rig.cycle();
    while (exec.pop_event(e)) {
    }
    if (!took_off && exec.phase() == control::FlightPhase::armed_idle && hal::to_seconds(now) > 3.0) {
      took_off = exec.takeoff(now, est, std::numeric_limits<double>::quiet_NaN());
    }
    if (exec.phase() == control::FlightPhase::holding) {
      held = true;
      if (holding_since < 0) holding_since = now;
      if (!started && now - holding_since > 2 * hal::kNsPerS) started = exec.start_mission(now, est, health);
    }
    if (started && !landing && exec.phase() == control::FlightPhase::at_waypoint) {
      landing = exec.request_land(now, est);
    }
  }
  const std::size_t allocated = allocations.count();
  CHECK(allocated == 0);
  CHECK(took_off);
  CHECK(held);
  CHECK(started);
  CHECK(landing);
  CHECK(exec.phase() == control::FlightPhase::disarmed);
  CHECK(rig.commander.counters().starts == 1);
  CHECK(rig.vehicle.truth().on_ground);
}
