#pragma once
// The control step's rig, for the control-step tests and benchmark: a
// simulated vehicle on the floor at (2, 2), the mission executive, the
// low-level commander into the simulated ARM7 (sim_arm7.hpp), and the
// estimate and health the image would hand the executive, made from the
// vehicle's measurement (a perfect estimate, 3 cm position sigma) on a 200 Hz
// clock from t = 1 s.
#include <cmath>
#include <cstdint>
#include <limits>

#include "control/mission/mission_executive.hpp"
#include "control/position/low_level_commander.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"
#include "tests/support/sim_arm7.hpp"

namespace test_support {

struct ControlRig {
  hal::sim::SimulatedVehicle vehicle;
  control::MissionExecutive exec;
  control::LowLevelCommander commander;
  msg::VehicleEstimate est;
  control::HealthInputs health;
  hal::TimeNs now = hal::kNsPerS;
  const hal::TimeNs period = hal::period_from_hz(200);
  // The base station is heard before this time only (a link that goes quiet).
  hal::TimeNs base_quiet_from = std::numeric_limits<hal::TimeNs>::max();
  // The battery voltage the health reports; NaN: the vehicle's measured one.
  double held_battery_voltage = std::numeric_limits<double>::quiet_NaN();

  ControlRig(const hal::sim::SimVehicleConfig& vehicle_config, std::uint64_t seed,
             const control::ExecutiveConfig& config = {})
      : vehicle(vehicle_config, seed), exec(config) {
    vehicle.place_on_floor(2, 2, 0);
  }

  // Advances the vehicle to `now` and reads its measurement into est and health.
  void start_clock() {
    vehicle.advance_to(now);
    sense();
  }
  void sense() {
    const hal::sim::Measurement m = vehicle.measure();
    est.stamp = m.t;
    est.position = m.position;
    est.velocity = m.velocity;
    est.roll = m.roll;
    est.pitch = m.pitch;
    est.yaw = m.yaw;
    est.position_valid = est.height_valid = true;
    est.position_sigma = 0.03;
    est.height = m.height;
    health.last_height_ns = health.last_autopilot_ns = now;
    if (now < base_quiet_from) health.last_base_ns = now;
    health.battery_voltage = std::isnan(held_battery_voltage) ? m.battery_voltage : held_battery_voltage;
    health.motors_running = vehicle.truth().motors_on;
  }
  const control::ExecutiveOutput& control_step() { return exec.step(now, est, health); }
  // The motor sequences and the CTRL_INPUT, as the image sends them.
  void command(const control::ExecutiveOutput& out) {
    command_vehicle(commander, vehicle, now, out.setpoint, out.commanding);
  }
  // One cycle: the clock and the vehicle a period on, sensed, the control step and its command.
  const control::ExecutiveOutput& cycle() {
    now += period;
    vehicle.advance_to(now);
    sense();
    const control::ExecutiveOutput& out = control_step();
    command(out);
    return out;
  }
};

}  // namespace test_support
