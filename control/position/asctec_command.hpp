#pragma once
// SI attitude/thrust setpoint <-> AscTec CTRL_INPUT command values.
//
// Wire ranges (reference/protocols.md): pitch, roll, yaw -2047..2047 (0
// neutral), thrust 0..4095 (0..100 %), ctrl bits 0..3 enable pitch, roll, yaw,
// thrust.
//
// Scaling (an assumption, not measured on our vehicle): the public CCNY
// asctec_mav_framework (asctec_hl_firmware, SIToLLCmd*) uses 2293.578 units
// per radian for roll and pitch (full stick 2047 = 0.8925 rad = 51.1 degrees)
// and 460.37235 units per rad/s of yaw rate (full stick = 4.45 rad/s = 255
// degrees/s), with thrust linear in percent (40.95 units per %). The same
// driver negates roll between its x-forward/y-left/z-up frame (ours) and the
// autopilot's stick convention, and keeps pitch and yaw-rate signs. We adopt
// exactly that; the simulated ARM7 (hal/sim/vehicle) is configured with the
// same numbers and tests/integration checks that the two agree. Whoever flies
// the real vehicle must confirm each sign on the bench (props off).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "hal/msg/setpoint.hpp"

namespace control {

namespace asctec_scale {
inline constexpr double kAngleUnitsPerRad = 2293.578;
inline constexpr double kYawRateUnitsPerRadPerS = 460.37235;
inline constexpr int kStickMax = 2047;
inline constexpr int kThrustMax = 4095;
inline constexpr double kRollSign = -1.0;  // wire roll = -roll
inline constexpr double kPitchSign = 1.0;
inline constexpr double kYawRateSign = 1.0;
inline constexpr std::int16_t kCtrlAllAxes = 0x0F;  // pitch, roll, yaw, thrust enabled
// The largest attitude and yaw rate a command can express.
inline constexpr double kMaxAngleRad = kStickMax / kAngleUnitsPerRad;
inline constexpr double kMaxYawRate = kStickMax / kYawRateUnitsPerRadPerS;
}  // namespace asctec_scale

struct CtrlInputValues {
  std::int16_t pitch = 0;
  std::int16_t roll = 0;
  std::int16_t yaw = 0;
  std::int16_t thrust = 0;
  std::int16_t ctrl = 0;
};

namespace detail {
inline std::int16_t to_stick(double v) {
  const double r = std::round(v);
  return static_cast<std::int16_t>(std::clamp(r, -double{asctec_scale::kStickMax}, double{asctec_scale::kStickMax}));
}
}  // namespace detail

// Saturates at the wire limits. Motors off gives zero thrust and neutral sticks.
inline CtrlInputValues to_ctrl_input(const msg::AttitudeThrustSetpoint& sp) {
  using namespace asctec_scale;
  CtrlInputValues out;
  out.ctrl = kCtrlAllAxes;
  if (!sp.motors_on) return out;
  out.roll = detail::to_stick(kRollSign * sp.roll * kAngleUnitsPerRad);
  out.pitch = detail::to_stick(kPitchSign * sp.pitch * kAngleUnitsPerRad);
  out.yaw = detail::to_stick(kYawRateSign * sp.yaw_rate * kYawRateUnitsPerRadPerS);
  out.thrust = static_cast<std::int16_t>(std::clamp(std::round(sp.thrust * kThrustMax), 0.0, double{kThrustMax}));
  return out;
}

inline msg::AttitudeThrustSetpoint from_ctrl_input(const CtrlInputValues& v) {
  using namespace asctec_scale;
  msg::AttitudeThrustSetpoint sp;
  sp.roll = kRollSign * v.roll / kAngleUnitsPerRad;
  sp.pitch = kPitchSign * v.pitch / kAngleUnitsPerRad;
  sp.yaw_rate = kYawRateSign * v.yaw / kYawRateUnitsPerRadPerS;
  sp.thrust = static_cast<double>(v.thrust) / kThrustMax;
  sp.motors_on = v.thrust > 0;
  return sp;
}

}  // namespace control
