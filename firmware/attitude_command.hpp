#pragma once
// What the control loop sends the AscTec LL, on the wire.
//
// The controller's setpoint becomes the link's SI command, scaled to
// CTRL_INPUT with the vehicle description's CommandScale; motors off gives
// neutral sticks and zero thrust, every axis still enabled, as the LL
// expects while disarmed. The low-level commander's motor sticks are wire
// positions (thrust 0, yaw at -2047 or +2047, or centred): the ARM7 reads
// the stick, not a rate, so they do not go through the scaling and its signs.
#include "control/position/low_level_commander.hpp"
#include "drivers/asctec/asctec_codec.hpp"
#include "drivers/asctec/attitude_command.hpp"
#include "hal/msg/setpoint.hpp"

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

// The commander's command as CTRL_INPUT; Kind::none has no wire form (neutral).
inline drivers::asctec::CtrlInput ctrl_input(const control::LowLevelCommand& c,
                                             const drivers::asctec::CommandScale& scale) noexcept {
  using Kind = control::LowLevelCommand::Kind;
  namespace a = drivers::asctec;
  if (c.kind == Kind::setpoint) return a::to_ctrl_input(attitude_command(c.setpoint), scale);
  a::CtrlInput w;
  w.ctrl = a::kCtrlPitch | a::kCtrlRoll | a::kCtrlYaw | a::kCtrlThrust;
  if (c.kind == Kind::start_stick) w.yaw = -2047;
  if (c.kind == Kind::stop_stick) w.yaw = 2047;
  return w;
}

}  // namespace firmware
