#pragma once
// What the control loop commands the low-level autopilot, in SI and the
// project's frames (body x forward, y left, z up; R = Rz(yaw) Ry(pitch) Rx(roll)).
// firmware/attitude_command.hpp and drivers/asctec's to_ctrl_input put it on
// CTRL_INPUT, with the vehicle description's scaling.
namespace msg {

struct AttitudeThrustSetpoint {
  double roll = 0;      // [rad]
  double pitch = 0;     // [rad]
  double yaw_rate = 0;  // [rad/s]
  double thrust = 0;    // collective thrust as a fraction of full scale, 0..1
  bool motors_on = false;
};

}  // namespace msg
