#include "control/position/position_controller.hpp"

#include <algorithm>
#include <cmath>

#include "hal/kit/angles.hpp"

namespace control {

PositionController::PositionController(const PositionControllerConfig& cfg) : cfg_(cfg), hover_(cfg.hover_thrust) {}

void PositionController::update_hover(const msg::VehicleEstimate& est, double dt) {
  // Vertical acceleration from the velocity estimate, low-pass filtered.
  if (!have_last_) {
    last_vz_ = est.velocity.z();
    have_last_ = true;
    return;
  }
  const double az_raw = (est.velocity.z() - last_vz_) / dt;
  last_vz_ = est.velocity.z();
  const double alpha = dt / (cfg_.accel_filter_tau + dt);
  az_filtered_ += alpha * (az_raw - az_filtered_);
  // Model: az = g * (T / hover) * cos(roll) cos(pitch) - g. Learn only near
  // hover, where the model's lag and drag matter least.
  const double tilt_cos = std::cos(est.roll) * std::cos(est.pitch);
  if (std::abs(az_filtered_) > 2.0 || tilt_cos < 0.8 || last_thrust_ <= 0) return;
  const double observed = last_thrust_ * tilt_cos * kGravity / (az_filtered_ + kGravity);
  hover_ += std::min(1.0, cfg_.hover_gain * dt) * (observed - hover_);
  hover_ = std::clamp(hover_, cfg_.hover_min, cfg_.hover_max);
}

msg::AttitudeThrustSetpoint PositionController::step(const Reference& ref, const msg::VehicleEstimate& est, double dt,
                                                bool integrate) {
  status_.saturated = false;
  if (dt <= 0) dt = 1e-3;
  if (integrate) {
    update_hover(est, dt);
  } else {
    have_last_ = false;
    az_filtered_ = 0;
  }

  // Outer loop: position -> velocity command.
  const Eigen::Vector3d e_p = ref.position - est.position;
  Eigen::Vector3d v_cmd = ref.velocity;
  v_cmd.x() += cfg_.kp_xy * e_p.x();
  v_cmd.y() += cfg_.kp_xy * e_p.y();
  v_cmd.z() += cfg_.kp_z * e_p.z();
  const double v_h = std::hypot(v_cmd.x(), v_cmd.y());
  if (v_h > cfg_.max_speed_xy) {
    v_cmd.x() *= cfg_.max_speed_xy / v_h;
    v_cmd.y() *= cfg_.max_speed_xy / v_h;
  }
  v_cmd.z() = std::clamp(v_cmd.z(), -cfg_.max_descent_rate, cfg_.max_climb_rate);

  // Inner loop: velocity -> acceleration, with feed-forward and integral.
  const Eigen::Vector3d e_v = v_cmd - est.velocity;
  Eigen::Vector3d a = ref.acceleration + integral_;
  a.x() += cfg_.drag_ff_xy * ref.velocity.x();
  a.y() += cfg_.drag_ff_xy * ref.velocity.y();
  a.z() += cfg_.drag_ff_z * ref.velocity.z();
  a.x() += cfg_.kv_xy * e_v.x();
  a.y() += cfg_.kv_xy * e_v.y();
  a.z() += cfg_.kv_z * e_v.z();
  status_.accel_command = a;

  // Thrust vector, at least 30 % of gravity so that attitude stays defined.
  double a_up = std::max(a.z() + kGravity, 0.3 * kGravity);
  bool sat = a.z() + kGravity < 0.3 * kGravity;
  double ax = a.x(), ay = a.y();
  const double a_h = std::hypot(ax, ay);
  const double a_h_max = a_up * std::tan(cfg_.max_tilt);
  if (a_h > a_h_max) {
    ax *= a_h_max / a_h;
    ay *= a_h_max / a_h;
    sat = true;
  }
  double thrust = hover_ * std::sqrt(ax * ax + ay * ay + a_up * a_up) / kGravity;
  if (thrust > cfg_.max_thrust) {
    // Keep the vertical component first: scale the horizontal part down.
    const double up_thrust = std::min(cfg_.max_thrust, hover_ * a_up / kGravity);
    const double h_room = std::sqrt(std::max(0.0, cfg_.max_thrust * cfg_.max_thrust - up_thrust * up_thrust));
    const double h_now = hover_ * std::hypot(ax, ay) / kGravity;
    if (h_now > h_room && h_now > 0) {
      ax *= h_room / h_now;
      ay *= h_room / h_now;
    }
    a_up = up_thrust * kGravity / hover_;
    thrust = cfg_.max_thrust;
    sat = true;
  } else if (thrust < cfg_.min_thrust) {
    thrust = cfg_.min_thrust;
    sat = true;
  }

  // Integral with anti-windup: conditional integration (not while the output
  // saturates in the direction the error pushes) and a clamp.
  if (integrate) {
    for (int i = 0; i < 3; ++i) {
      const double ki = i < 2 ? cfg_.ki_xy : cfg_.ki_z;
      const double lim = i < 2 ? cfg_.integral_limit_xy : cfg_.integral_limit_z;
      const double grow = ki * e_p[i] * dt;
      const bool pushes_further = sat && (integral_[i] == 0 || grow * integral_[i] > 0);
      if (!pushes_further) integral_[i] = std::clamp(integral_[i] + grow, -lim, lim);
      if (std::abs(integral_[i]) >= lim) sat = true;
    }
  }

  // Attitude: the thrust direction expressed in the yaw frame. With
  // R = Rz Ry Rx the body z axis is (sin p cos r, -sin r, cos p cos r) there.
  const double cy = std::cos(est.yaw), sy = std::sin(est.yaw);
  const double ax_y = cy * ax + sy * ay;
  const double ay_y = -sy * ax + cy * ay;
  msg::AttitudeThrustSetpoint sp;
  sp.pitch = std::atan2(ax_y, a_up);
  sp.roll = std::atan2(-ay_y, std::hypot(ax_y, a_up));
  sp.thrust = thrust;
  sp.yaw_rate = std::clamp(ref.yaw_rate + cfg_.yaw_gain * hal::kit::angle_difference(ref.yaw, est.yaw), -cfg_.max_yaw_rate,
                           cfg_.max_yaw_rate);
  sp.motors_on = true;

  last_thrust_ = thrust;
  status_.integral = integral_;
  status_.hover_thrust = hover_;
  status_.saturated = sat;
  return sp;
}

}  // namespace control
