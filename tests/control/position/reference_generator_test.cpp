#include <catch2/catch.hpp>
#include <cmath>

#include "control/position/reference_generator.hpp"

using control::ReferenceGenerator;
using control::ReferenceLimits;
using Eigen::Vector3d;

namespace {
struct Trace {
  double max_speed_xy = 0, max_vz_up = 0, max_vz_down = 0, max_acc_xy = 0, max_acc_z = 0;
  double max_pos_jump = 0, max_vel_jump = 0, max_acc_step = 0;
  int steps = 0;
};

Trace run_until_settled(ReferenceGenerator& g, double dt, int max_steps = 100000) {
  Trace t;
  Vector3d p_prev = g.current().position, v_prev = g.current().velocity, a_prev = g.current().acceleration;
  for (int i = 0; i < max_steps; ++i) {
    const auto& r = g.step(dt);
    t.max_speed_xy = std::max(t.max_speed_xy, std::hypot(r.velocity.x(), r.velocity.y()));
    t.max_vz_up = std::max(t.max_vz_up, r.velocity.z());
    t.max_vz_down = std::max(t.max_vz_down, -r.velocity.z());
    t.max_acc_xy = std::max(t.max_acc_xy, std::hypot(r.acceleration.x(), r.acceleration.y()));
    t.max_acc_z = std::max(t.max_acc_z, std::abs(r.acceleration.z()));
    t.max_pos_jump = std::max(t.max_pos_jump, (r.position - p_prev).norm());
    t.max_vel_jump = std::max(t.max_vel_jump, (r.velocity - v_prev).norm());
    t.max_acc_step = std::max(t.max_acc_step, (r.acceleration - a_prev).norm());
    p_prev = r.position;
    v_prev = r.velocity;
    a_prev = r.acceleration;
    ++t.steps;
    if (g.settled()) break;
  }
  return t;
}
}  // namespace

TEST_CASE("a segment ends exactly at the goal, at rest, within the speed and acceleration limits") {
  ReferenceLimits lim;
  lim.speed_xy = 1.0;
  lim.climb_rate = 0.5;
  lim.accel_xy = 0.8;
  lim.accel_z = 0.4;
  ReferenceGenerator g(lim);
  g.reset_to(Vector3d(1, 1, 1), 0);
  g.go_to(Vector3d(9, 5, 3), 0);
  const double dt = 0.005;
  const Trace t = run_until_settled(g, dt);
  REQUIRE(g.settled());
  CHECK((g.current().position - Vector3d(9, 5, 3)).norm() < 1e-9);
  CHECK(g.current().velocity.norm() == 0.0);
  CHECK(t.max_speed_xy <= lim.speed_xy + 1e-9);
  CHECK(t.max_vz_up <= lim.climb_rate + 1e-9);
  CHECK(t.max_acc_xy <= lim.accel_xy + 1e-9);
  CHECK(t.max_acc_z <= lim.accel_z + 1e-9);
  // No step: each 5 ms moves the reference at most by speed * dt.
  CHECK(t.max_pos_jump <= std::hypot(lim.speed_xy, lim.climb_rate) * dt + 1e-9);
  CHECK(t.max_vel_jump <= std::hypot(lim.accel_xy, lim.accel_z) * dt + 1e-9);
  // The climb (2 m at 0.5 m/s) is the limiting axis: it takes at least 4 s.
  CHECK(t.steps * dt >= 4.0);
  // The acceleration is continuous too: no step larger than the jerk bound
  // pi * a / t_acc allows in one step.
  CHECK(t.max_acc_step < 0.02);
}

TEST_CASE("a short segment peaks below the speed limit (no cruise)") {
  ReferenceLimits lim;
  lim.speed_xy = 2.0;
  lim.accel_xy = 1.0;
  ReferenceGenerator g(lim);
  g.reset_to(Vector3d(0, 0, 1), 0);
  g.go_to(Vector3d(1, 0, 1), 0);
  const Trace t = run_until_settled(g, 0.001);
  // L = 1 m, peak a = 1: v_peak = sqrt(L a / 2) = 0.707 m/s, 2 x t_acc = 4 v_peak / a = 2.83 s.
  CHECK(t.max_speed_xy == Approx(std::sqrt(0.5)).margin(2e-3));
  CHECK(t.max_acc_xy == Approx(1.0).margin(1e-3));
  CHECK(t.steps * 0.001 == Approx(4 * std::sqrt(0.5)).margin(5e-3));
}

TEST_CASE("go_to while moving brakes first, so the velocity stays continuous") {
  ReferenceGenerator g;
  g.reset_to(Vector3d(0, 0, 1), 0);
  g.go_to(Vector3d(10, 0, 1), 0);
  for (int i = 0; i < 400; ++i) g.step(0.005);  // 2 s in: moving along +x
  REQUIRE(g.current().velocity.x() > 0.5);
  g.go_to(Vector3d(0, 5, 1), 0);
  const Trace t = run_until_settled(g, 0.005);
  CHECK(g.settled());
  CHECK((g.current().position - Vector3d(0, 5, 1)).norm() < 1e-9);
  CHECK(t.max_vel_jump <= g.limits().accel_xy * 0.005 + 1e-9);
}

TEST_CASE("brake stops at the acceleration limit and then holds") {
  ReferenceGenerator g;
  g.reset_to(Vector3d(0, 0, 2), 0);
  g.go_to(Vector3d(10, 0, 2), 0);
  for (int i = 0; i < 600; ++i) g.step(0.005);
  const double v0 = g.current().velocity.x();
  const double x0 = g.current().position.x();
  REQUIRE(v0 > 0.9);
  g.brake();
  run_until_settled(g, 0.005);
  CHECK(g.mode() == ReferenceGenerator::Mode::hold);
  // Stopping distance v^2 / (2 a).
  CHECK(g.current().position.x() - x0 == Approx(v0 * v0 / (2 * g.limits().accel_xy)).margin(0.01));
}

TEST_CASE("an estimator reset shifts the reference by the delta, then re-plans smoothly to the same goal") {
  ReferenceGenerator g;
  g.reset_to(Vector3d(0, 0, 1), 0);
  g.go_to(Vector3d(4, 0, 1), 0);
  for (int i = 0; i < 200; ++i) g.step(0.005);
  const Vector3d before = g.current().position;
  const Vector3d delta(0.7, -0.3, 0.1);
  g.shift(delta);
  CHECK((g.current().position - (before + delta)).norm() < 1e-12);
  const Trace t = run_until_settled(g, 0.005);
  // No velocity or acceleration step across the reset, none afterwards.
  CHECK(t.max_vel_jump <= std::hypot(g.limits().accel_xy, g.limits().accel_z) * 0.005 + 1e-9);
  CHECK(t.max_acc_step < 0.02);
  CHECK((g.current().position - Vector3d(4, 0, 1)).norm() < 1e-9);
}

TEST_CASE("a reset while holding moves the reference, then back to the held point") {
  ReferenceGenerator g;
  g.reset_to(Vector3d(2, 2, 2), 0);
  g.shift(Vector3d(0.5, 0, 0));
  CHECK(g.current().position.x() == Approx(2.5));
  CHECK(g.mode() == ReferenceGenerator::Mode::segment);
  run_until_settled(g, 0.005);
  CHECK((g.current().position - Vector3d(2, 2, 2)).norm() < 1e-9);
}

TEST_CASE("velocity mode ramps to a clamped descent rate") {
  ReferenceLimits lim;
  lim.descent_rate = 0.4;
  lim.accel_z = 0.5;
  ReferenceGenerator g(lim);
  g.reset_to(Vector3d(0, 0, 3), 0);
  g.set_velocity(Vector3d(0, 0, -2.0));
  for (int i = 0; i < 100; ++i) g.step(0.01);  // 1 s: ramp of 0.8 s at 0.5 m/s^2
  CHECK(g.current().velocity.z() == Approx(-0.4));
}

TEST_CASE("yaw turns the short way round at the yaw-rate limit") {
  ReferenceLimits lim;
  lim.yaw_rate = 0.5;
  ReferenceGenerator g(lim);
  g.reset_to(Vector3d(0, 0, 1), 3.0);
  g.go_to(Vector3d(0, 0, 1), -3.0);  // 0.28 rad the short way, through pi
  const Trace t = run_until_settled(g, 0.01);
  CHECK(g.current().yaw == Approx(-3.0).margin(1e-9));
  CHECK(t.steps * 0.01 < 1.0);
}
