#include "estimation/vo/gyro_yaw.hpp"

#include <cmath>

#include "estimation/vo/floor_geometry.hpp"

namespace estimation::vo {

double gyro_heading_increment(double roll_prev, double pitch_prev, const Eigen::Matrix3d& delta) {
  const Eigen::Matrix3d R_LB = rotation_rpy(roll_prev, pitch_prev, 0.0);
  return yaw_of(R_LB * delta);
}

Eigen::Matrix3d rotation_from_rates(const Eigen::Vector3d& w_prev, const Eigen::Vector3d& w_cur,
                                    double dt) {
  const Eigen::Vector3d phi = 0.5 * (w_prev + w_cur) * dt;
  const double angle = phi.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

GyroYawCalibrator::GyroYawCalibrator(const Settings& s) : s_(s) { reset(); }

void GyroYawCalibrator::reset() {
  scale_ = s_.scale_initial;
  bias_ = 0.0;
  P_.setZero();
  P_(0, 0) = s_.scale_sigma * s_.scale_sigma;
  P_(1, 1) = s_.bias_sigma * s_.bias_sigma;
}

double GyroYawCalibrator::calibration_variance(double dyaw_gyro, double dt) const {
  const Eigen::Vector2d h(dyaw_gyro, dt);
  return h.dot(P_ * h);
}

void GyroYawCalibrator::observe(double dyaw_gyro, double dyaw_visual, double visual_var,
                                double gyro_var, double dt) {
  if (!s_.estimate || !(dt > 0.0) || !std::isfinite(dyaw_gyro) || !std::isfinite(dyaw_visual))
    return;
  P_(0, 0) += s_.scale_walk * s_.scale_walk * dt;
  P_(1, 1) += s_.bias_walk * s_.bias_walk * dt;
  const Eigen::Vector2d h(dyaw_gyro, dt);
  const double innovation = dyaw_visual - corrected(dyaw_gyro, dt);
  const double S = h.dot(P_ * h) + visual_var + scale_ * scale_ * gyro_var;
  // Reject gross disagreements (a visual outlier must not bend the calibration).
  if (innovation * innovation > 25.0 * S) return;
  const Eigen::Vector2d K = P_ * h / S;
  scale_ += K(0) * innovation;
  bias_ += K(1) * innovation;
  P_ = (Eigen::Matrix2d::Identity() - K * h.transpose()) * P_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

}  // namespace estimation::vo
