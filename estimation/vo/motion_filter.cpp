#include "estimation/vo/motion_filter.hpp"

namespace estimation::vo {

void ConstantAccelerationFilter::reset() {
  axis_ = {};
  initialised_ = false;
}

void ConstantAccelerationFilter::predict_axis(Axis& a, double dt, double q) {
  Eigen::Matrix2d F;
  F << 1.0, dt, 0.0, 1.0;
  Eigen::Matrix2d Q;  // white jerk of spectral density q, integrated over dt
  Q << q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt * dt / 2.0, q * dt;
  a.x = F * a.x;
  a.P = F * a.P * F.transpose() + Q;
}

void ConstantAccelerationFilter::update_axis(Axis& a, double dt, double z, double r) {
  // H = [dt 0]
  const double innovation = z - dt * a.x(0);
  const double S = dt * dt * a.P(0, 0) + r;
  const Eigen::Vector2d K = a.P.col(0) * (dt / S);
  a.x += K * innovation;
  const Eigen::Matrix2d I_KH = Eigen::Matrix2d::Identity() - K * Eigen::RowVector2d(dt, 0.0);
  // Joseph form: stays symmetric positive definite.
  a.P = I_KH * a.P * I_KH.transpose() + K * r * K.transpose();
}

void ConstantAccelerationFilter::predict(double dt) {
  if (!initialised_ || !(dt > 0.0)) return;
  predict_axis(axis_[0], dt, noise_.jerk_psd_xy);
  predict_axis(axis_[1], dt, noise_.jerk_psd_xy);
  predict_axis(axis_[2], dt, noise_.jerk_psd_yaw);
}

void ConstantAccelerationFilter::update(double dt, const Eigen::Vector3d& increment,
                                        const Eigen::Vector3d& variance) {
  if (!(dt > 0.0)) return;
  if (!initialised_) {
    for (int i = 0; i < 3; ++i) {
      axis_[static_cast<std::size_t>(i)].x << increment(i) / dt, 0.0;
      const double q = i < 2 ? noise_.jerk_psd_xy : noise_.jerk_psd_yaw;
      // Velocity known to the measurement's accuracy; acceleration to what
      // the jerk noise allows in one second.
      axis_[static_cast<std::size_t>(i)].P << variance(i) / (dt * dt), 0.0, 0.0, q;
    }
    initialised_ = true;
    return;
  }
  predict(dt);
  for (int i = 0; i < 3; ++i)
    update_axis(axis_[static_cast<std::size_t>(i)], dt, increment(i), variance(i));
}

}  // namespace estimation::vo
