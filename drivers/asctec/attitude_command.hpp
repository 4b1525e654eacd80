#pragma once
// The SI command the AsctecLink sends to the LL's attitude controller (the
// codec scales it onto CTRL_INPUT). Driver-side: what crosses from control is
// msg::AttitudeThrustSetpoint (hal/msg/setpoint.hpp).
namespace drivers::asctec {

// A command for the LL's attitude controller, in the project's frame.
struct AttitudeCommand {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double thrust = 0.0;  // 0..1 of full thrust
  bool enable_roll = true;
  bool enable_pitch = true;
  bool enable_yaw = true;
  bool enable_thrust = true;
};

}  // namespace drivers::asctec
