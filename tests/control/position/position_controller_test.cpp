#include <catch2/catch.hpp>
#include <cmath>

#include "control/position/position_controller.hpp"

using control::PositionController;
using control::PositionControllerConfig;
using control::Reference;
using Eigen::Vector3d;

namespace {
msg::VehicleEstimate at(const Vector3d& p, double yaw = 0) {
  msg::VehicleEstimate e;
  e.position = p;
  e.yaw = yaw;
  e.position_valid = true;
  return e;
}
Reference hold(const Vector3d& p, double yaw = 0) {
  Reference r;
  r.position = p;
  r.yaw = yaw;
  return r;
}
}  // namespace

TEST_CASE("at the reference and at rest the controller commands level hover thrust") {
  PositionControllerConfig cfg;
  cfg.hover_thrust = 0.47;
  PositionController c(cfg);
  const auto sp = c.step(hold(Vector3d(1, 2, 3)), at(Vector3d(1, 2, 3)), 0.005, false);
  CHECK(sp.motors_on);
  CHECK(sp.roll == Approx(0).margin(1e-12));
  CHECK(sp.pitch == Approx(0).margin(1e-12));
  CHECK(sp.thrust == Approx(0.47));
  CHECK(sp.yaw_rate == Approx(0).margin(1e-12));
}

TEST_CASE("a reference ahead (+x) pitches nose down, one to the left (+y) rolls left-up... i.e. negative roll") {
  // Body z = (sin p cos r, -sin r, cos p cos r): +x acceleration needs pitch > 0,
  // +y acceleration needs roll < 0.
  PositionController c;
  const auto fwd = c.step(hold(Vector3d(1, 0, 1)), at(Vector3d(0, 0, 1)), 0.005, false);
  CHECK(fwd.pitch > 0.05);
  CHECK(fwd.roll == Approx(0).margin(1e-9));
  const auto left = c.step(hold(Vector3d(0, 1, 1)), at(Vector3d(0, 0, 1)), 0.005, false);
  CHECK(left.roll < -0.05);
  CHECK(left.pitch == Approx(0).margin(1e-9));
}

TEST_CASE("the horizontal command is expressed in the yaw frame") {
  PositionController c;
  // Facing +y (yaw 90 deg), a target at +y is straight ahead: pitch, no roll.
  const auto sp = c.step(hold(Vector3d(0, 1, 1), 1.5707963267948966),
                         at(Vector3d(0, 0, 1), 1.5707963267948966), 0.005, false);
  CHECK(sp.pitch > 0.05);
  CHECK(sp.roll == Approx(0).margin(1e-9));
}

TEST_CASE("a far reference is tilt-limited and climb-rate-limited") {
  PositionControllerConfig cfg;
  cfg.max_tilt = 0.3;
  PositionController c(cfg);
  const auto sp = c.step(hold(Vector3d(50, -40, 1)), at(Vector3d(0, 0, 1)), 0.005, false);
  const double tilt = std::acos(std::cos(sp.roll) * std::cos(sp.pitch));
  CHECK(tilt <= 0.3 + 1e-9);
  CHECK(tilt > 0.29);
  CHECK(c.status().saturated);
  // Far above: the velocity command is clamped at the climb rate, so the
  // acceleration command is kv_z * max_climb_rate.
  PositionController c2(cfg);
  c2.step(hold(Vector3d(0, 0, 30)), at(Vector3d(0, 0, 1)), 0.005, false);
  CHECK(c2.status().accel_command.z() == Approx(cfg.kv_z * cfg.max_climb_rate));
}

TEST_CASE("reference acceleration is fed forward") {
  PositionController c;
  Reference r = hold(Vector3d(0, 0, 1));
  r.acceleration = Vector3d(0.5, 0, 0);
  c.step(r, at(Vector3d(0, 0, 1)), 0.005, false);
  CHECK(c.status().accel_command.x() == Approx(0.5));
  const double expected_pitch = std::atan2(0.5, control::kGravity);
  CHECK(c.step(r, at(Vector3d(0, 0, 1)), 0.005, false).pitch == Approx(expected_pitch));
}

TEST_CASE("the integral grows with a steady error, stops at its limit, and not at all on the ground") {
  PositionControllerConfig cfg;
  cfg.integral_limit_xy = 0.5;
  PositionController c(cfg);
  for (int i = 0; i < 200; ++i) c.step(hold(Vector3d(0.1, 0, 1)), at(Vector3d(0, 0, 1)), 0.005, false);
  CHECK(c.status().integral.norm() == 0.0);
  for (int i = 0; i < 200; ++i) c.step(hold(Vector3d(0.1, 0, 1)), at(Vector3d(0, 0, 1)), 0.005, true);
  // ki * e * t = 0.4 * 0.1 * 1 s
  CHECK(c.status().integral.x() == Approx(cfg.ki_xy * 0.1 * 1.0).epsilon(0.01));
  for (int i = 0; i < 100000; ++i) c.step(hold(Vector3d(0.1, 0, 1)), at(Vector3d(0, 0, 1)), 0.005, true);
  CHECK(c.status().integral.x() == Approx(0.5));
}

TEST_CASE("anti-windup: a saturated output does not wind the integral further") {
  PositionControllerConfig cfg;
  cfg.max_tilt = 0.2;
  PositionController c(cfg);
  for (int i = 0; i < 2000; ++i) c.step(hold(Vector3d(30, 0, 1)), at(Vector3d(0, 0, 1)), 0.005, true);
  CHECK(c.status().saturated);
  CHECK(c.status().integral.x() < 0.05);  // would be 0.4*30*10 = 120 without anti-windup (clamped at 1.5)
}

TEST_CASE("hover thrust estimate converges to the thrust that holds altitude") {
  PositionControllerConfig cfg;
  cfg.hover_thrust = 0.5;
  PositionController c(cfg);
  // A vehicle whose true hover thrust is 0.42: az = g (T / 0.42 - 1), integrated here.
  double z = 1, vz = 0;
  const double dt = 0.005;
  for (int i = 0; i < 20 * 200; ++i) {
    auto e = at(Vector3d(0, 0, z));
    e.velocity = Vector3d(0, 0, vz);
    const auto sp = c.step(hold(Vector3d(0, 0, 1)), e, dt, true);
    const double az = control::kGravity * (sp.thrust / 0.42 - 1);
    vz += az * dt;
    z += vz * dt;
  }
  CHECK(c.hover_thrust() == Approx(0.42).margin(0.01));
  CHECK(z == Approx(1.0).margin(0.02));
}

TEST_CASE("yaw rate follows the yaw error the short way and is limited") {
  PositionController c;
  const auto sp = c.step(hold(Vector3d(0, 0, 1), -3.0), at(Vector3d(0, 0, 1), 3.0), 0.005, false);
  CHECK(sp.yaw_rate > 0);  // 3 -> -3 is +0.28 rad through pi
  const auto big = c.step(hold(Vector3d(0, 0, 1), 2.0), at(Vector3d(0, 0, 1), 0.0), 0.005, false);
  CHECK(big.yaw_rate == Approx(c.config().max_yaw_rate));
}

TEST_CASE("the drag of the reference velocity is fed forward") {
  PositionControllerConfig cfg;
  cfg.drag_ff_xy = 0.3;
  PositionController c(cfg);
  Reference r = hold(Vector3d(0, 0, 1));
  r.velocity = Vector3d(1.0, 0, 0);
  auto e = at(Vector3d(0, 0, 1));
  e.velocity = Vector3d(1.0, 0, 0);  // on the reference: only feed-forward acts
  c.step(r, e, 0.005, false);
  CHECK(c.status().accel_command.x() == Approx(0.3));
}
