#include "control/position/reference_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hal/kit/angles.hpp"

namespace control {

using hal::kit::kPi;
using hal::kit::wrap_angle;

namespace {
// The largest speed (or acceleration) along unit direction u that keeps the
// horizontal part within xy and the vertical part within up/down.
double line_limit(const Eigen::Vector3d& u, double xy, double up, double down) {
  double lim = std::numeric_limits<double>::infinity();
  const double h = std::hypot(u.x(), u.y());
  if (h > 1e-9) lim = std::min(lim, xy / h);
  if (u.z() > 1e-9) lim = std::min(lim, up / u.z());
  if (u.z() < -1e-9) lim = std::min(lim, down / -u.z());
  return lim;
}
}  // namespace

void ReferenceGenerator::reset_to(const Eigen::Vector3d& p, double yaw) {
  ref_ = Reference{};
  ref_.position = p;
  ref_.yaw = wrap_angle(yaw);
  yaw_goal_ = ref_.yaw;
  goal_ = p;
  mode_ = Mode::hold;
  goal_pending_ = false;
  correction_.setZero();
}

void ReferenceGenerator::go_to(const Eigen::Vector3d& goal, double yaw) {
  goal_ = goal;
  yaw_goal_ = wrap_angle(yaw);
  if (ref_.velocity.squaredNorm() > 1e-12) {
    goal_pending_ = true;
    v_target_.setZero();
    mode_ = Mode::velocity;
    return;
  }
  start_segment();
}

void ReferenceGenerator::start_segment() {
  goal_pending_ = false;
  correction_.setZero();
  start_ = ref_.position;
  const Eigen::Vector3d d = goal_ - start_;
  length_ = d.norm();
  t_seg_ = 0;
  ref_.velocity.setZero();
  ref_.acceleration.setZero();
  if (length_ < 1e-6) {
    ref_.position = goal_;
    mode_ = Mode::hold;
    return;
  }
  dir_ = d / length_;
  const double v_line = line_limit(dir_, limits_.speed_xy, limits_.climb_rate, limits_.descent_rate);
  a_line_ = line_limit(dir_, limits_.accel_xy, limits_.accel_z, limits_.accel_z);
  // Acceleration a(t) = a_line sin^2(pi t / t_acc) while speeding up (and its
  // mirror while slowing down): continuous, zero at both ends, jerk bounded by
  // pi a_line / t_acc. Its mean is a_line / 2, so t_acc = 2 v_peak / a_line,
  // and speeding up plus slowing down covers v_peak * t_acc.
  v_peak_ = std::min(v_line, std::sqrt(length_ * a_line_ / 2));  // no cruise when short
  t_acc_ = 2 * v_peak_ / a_line_;
  t_cruise_ = (length_ - v_peak_ * t_acc_) / v_peak_;
  if (t_cruise_ < 0) t_cruise_ = 0;
  mode_ = Mode::segment;
}

void ReferenceGenerator::brake() {
  goal_pending_ = false;
  correction_.setZero();
  v_target_.setZero();
  mode_ = Mode::velocity;
}

void ReferenceGenerator::set_velocity(const Eigen::Vector3d& v) {
  goal_pending_ = false;
  correction_.setZero();
  v_target_ = v;
  const double h = std::hypot(v.x(), v.y());
  if (h > limits_.speed_xy) {
    v_target_.x() *= limits_.speed_xy / h;
    v_target_.y() *= limits_.speed_xy / h;
  }
  v_target_.z() = std::clamp(v.z(), -limits_.descent_rate, limits_.climb_rate);
  if (mode_ == Mode::segment || mode_ == Mode::hold) mode_ = Mode::velocity;
}

void ReferenceGenerator::shift(const Eigen::Vector3d& delta) {
  // The vehicle did not move; its estimate did. Move the reference with the
  // estimate (no step in the error). The goal stays where it is in the world
  // frame, which the reset has just estimated better: a segment in progress
  // finishes in the shifted frame (no change of its smooth profile), and a
  // short segment then corrects by the delta.
  ref_.position += delta;
  switch (mode_) {
    case Mode::segment:
      start_ += delta;
      goal_ += delta;
      correction_ -= delta;
      break;
    case Mode::hold:
      start_segment();  // at rest: a short, smooth segment back to the goal
      break;
    case Mode::velocity:
      break;  // a pending goal stays pending; a velocity (landing) is frame-free
  }
}

void ReferenceGenerator::step_velocity(double dt) {
  // Ramp the velocity toward the target, horizontal and vertical parts each
  // within their acceleration limit.
  Eigen::Vector3d dv = v_target_ - ref_.velocity;
  const double h = std::hypot(dv.x(), dv.y());
  const double max_h = limits_.accel_xy * dt;
  if (h > max_h) {
    dv.x() *= max_h / h;
    dv.y() *= max_h / h;
  }
  dv.z() = std::clamp(dv.z(), -limits_.accel_z * dt, limits_.accel_z * dt);
  const Eigen::Vector3d v_old = ref_.velocity;
  ref_.velocity += dv;
  ref_.acceleration = dv / dt;
  ref_.position += 0.5 * (v_old + ref_.velocity) * dt;
  if (v_target_.squaredNorm() == 0 && ref_.velocity.squaredNorm() < 1e-18) {
    ref_.velocity.setZero();
    ref_.acceleration.setZero();
    if (goal_pending_) {
      start_segment();
    } else {
      goal_ = ref_.position;
      mode_ = Mode::hold;
    }
  }
}

void ReferenceGenerator::step_yaw(double dt) {
  const double err = wrap_angle(yaw_goal_ - ref_.yaw);
  const double max_step = limits_.yaw_rate * dt;
  const double step = std::clamp(err, -max_step, max_step);
  ref_.yaw = wrap_angle(ref_.yaw + step);
  ref_.yaw_rate = step / dt;
}

const Reference& ReferenceGenerator::step(double dt) {
  if (dt <= 0) return ref_;
  switch (mode_) {
    case Mode::hold:
      ref_.velocity.setZero();
      ref_.acceleration.setZero();
      break;
    case Mode::velocity:
      step_velocity(dt);
      break;
    case Mode::segment: {
      t_seg_ += dt;
      const double t = t_seg_;
      const double t_total = 2 * t_acc_ + t_cruise_;
      double s = 0, sd = 0, sdd = 0;
      if (t >= t_total) {
        s = length_;
        mode_ = Mode::hold;
      } else if (t < t_acc_) {
        const double w = kPi / t_acc_, sn = std::sin(w * t);
        sdd = a_line_ * sn * sn;
        sd = a_line_ * (t / 2 - std::sin(2 * w * t) / (4 * w));
        s = a_line_ * (t * t / 4 + (std::cos(2 * w * t) - 1) / (8 * w * w));
      } else if (t < t_acc_ + t_cruise_) {
        sd = v_peak_;
        s = 0.5 * v_peak_ * t_acc_ + v_peak_ * (t - t_acc_);
      } else {
        const double td = t_total - t;  // time left: the mirror image of speeding up
        const double w = kPi / t_acc_, sn = std::sin(w * td);
        sdd = -a_line_ * sn * sn;
        sd = a_line_ * (td / 2 - std::sin(2 * w * td) / (4 * w));
        s = length_ - a_line_ * (td * td / 4 + (std::cos(2 * w * td) - 1) / (8 * w * w));
      }
      ref_.position = mode_ == Mode::hold ? goal_ : Eigen::Vector3d(start_ + dir_ * s);
      ref_.velocity = dir_ * sd;
      ref_.acceleration = dir_ * sdd;
      if (mode_ == Mode::hold && correction_.squaredNorm() > 0) {
        goal_ += correction_;  // the reset's correction, now that we are at rest
        correction_.setZero();
        start_segment();
      }
      break;
    }
  }
  step_yaw(dt);
  return ref_;
}

bool ReferenceGenerator::settled() const {
  return mode_ == Mode::hold && std::abs(wrap_angle(yaw_goal_ - ref_.yaw)) < 1e-6;
}

}  // namespace control
