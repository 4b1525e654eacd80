#pragma once
// The controller's setpoint as the command the AscTec link sends (then
// scaled to CTRL_INPUT by drivers::asctec::to_ctrl_input with the vehicle
// description's CommandScale). Motors off: neutral sticks and zero thrust,
// every axis still enabled, as the LL expects while disarmed.
#include "hal/msg/setpoint.hpp"
#include "hal/msg/autopilot.hpp"

namespace firmware {

inline drivers::asctec::AttitudeCommand attitude_command(const msg::AttitudeThrustSetpoint& sp) noexcept {
  drivers::asctec::AttitudeCommand c;  // every axis enabled
  if (!sp.motors_on) return c;
  c.roll_rad = sp.roll;
  c.pitch_rad = sp.pitch;
  c.yaw_rate_rad_s = sp.yaw_rate;
  c.thrust = sp.thrust;
  return c;
}

}  // namespace firmware
