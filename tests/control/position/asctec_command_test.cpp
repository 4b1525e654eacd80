#include <catch2/catch.hpp>

#include "control/position/asctec_command.hpp"

using control::CtrlInputValues;
namespace s = control::asctec_scale;

TEST_CASE("full stick is about 51 degrees of roll and pitch and 255 degrees/s of yaw rate") {
  CHECK(s::kMaxAngleRad * 180 / 3.14159265358979 == Approx(51.14).margin(0.01));
  CHECK(s::kMaxYawRate * 180 / 3.14159265358979 == Approx(254.8).margin(0.1));
}

TEST_CASE("SI setpoints map to CTRL_INPUT values with the documented signs, and back") {
  msg::AttitudeThrustSetpoint sp;
  sp.roll = 0.1;
  sp.pitch = -0.2;
  sp.yaw_rate = 0.5;
  sp.thrust = 0.5;
  sp.motors_on = true;
  const CtrlInputValues v = control::to_ctrl_input(sp);
  CHECK(v.roll == -229);   // -0.1 * 2293.578, rounded
  CHECK(v.pitch == -459);
  CHECK(v.yaw == 230);
  CHECK(v.thrust == 2048);  // 0.5 * 4095 rounded
  CHECK(v.ctrl == 0x0F);
  const msg::AttitudeThrustSetpoint back = control::from_ctrl_input(v);
  CHECK(back.roll == Approx(0.1).margin(1.0 / s::kAngleUnitsPerRad));
  CHECK(back.pitch == Approx(-0.2).margin(1.0 / s::kAngleUnitsPerRad));
  CHECK(back.yaw_rate == Approx(0.5).margin(1.0 / s::kYawRateUnitsPerRadPerS));
  CHECK(back.thrust == Approx(0.5).margin(1.0 / 4095));
}

TEST_CASE("commands saturate at the wire limits and motors-off sends zero thrust") {
  msg::AttitudeThrustSetpoint sp;
  sp.roll = -3;
  sp.pitch = 3;
  sp.yaw_rate = -20;
  sp.thrust = 1.7;
  sp.motors_on = true;
  CtrlInputValues v = control::to_ctrl_input(sp);
  CHECK(v.roll == 2047);
  CHECK(v.pitch == 2047);
  CHECK(v.yaw == -2047);
  CHECK(v.thrust == 4095);
  sp.motors_on = false;
  v = control::to_ctrl_input(sp);
  CHECK(v.thrust == 0);
  CHECK(v.roll == 0);
  CHECK(v.pitch == 0);
  CHECK(v.yaw == 0);
}
