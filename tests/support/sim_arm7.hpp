#pragma once
// The low-level commander's command straight into the simulated ARM7, for
// the control-step tests and benchmark (no wire quantisation: the control
// step is what they measure). The motor sticks are full deflections at zero
// thrust, as firmware/attitude_command.hpp puts them on the wire.
#include "control/position/low_level_commander.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"

namespace test_support {

inline hal::sim::AttitudeTargets arm7_targets(const control::LowLevelCommand& c) {
  using Kind = control::LowLevelCommand::Kind;
  hal::sim::AttitudeTargets t;
  t.thrust_enabled = t.yaw_enabled = true;
  if (c.kind == Kind::setpoint && c.setpoint.motors_on) {
    t.roll = c.setpoint.roll;
    t.pitch = c.setpoint.pitch;
    t.yaw_rate = c.setpoint.yaw_rate;
    t.thrust = c.setpoint.thrust;
  }
  if (c.kind == Kind::start_stick) t.yaw_stick = -1.0;
  if (c.kind == Kind::stop_stick) t.yaw_stick = 1.0;
  return t;
}

// One control cycle's command: the commander's sequences, then the vehicle.
inline void command_vehicle(control::LowLevelCommander& commander, hal::sim::SimulatedVehicle& vehicle,
                            hal::TimeNs now, const msg::AttitudeThrustSetpoint& sp, bool commanding) {
  const control::AutopilotReport ll{true, vehicle.serial_enabled(), vehicle.truth().motors_on};
  const control::LowLevelCommand c = commander.step(now, sp, commanding, ll);
  if (c.kind != control::LowLevelCommand::Kind::none) vehicle.command(arm7_targets(c), now);
}

}  // namespace test_support
