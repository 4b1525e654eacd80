#pragma once
// Gyro heading increments for the onboard mode (yaw not fed), with an online
// calibration of the gyro's yaw scale and bias against the visual increments:
//   dyaw_visual = scale * dyaw_gyro + bias * dt + noise,
// a 2-state Kalman filter (random walk on scale and bias). The scale is only
// observable while the vehicle turns; in a hover the bias still is.
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace estimation::vo {

// Heading change of the body between two frames from the gyro: the yaw of
// R_LB(roll, pitch) * delta, where delta = R_{B(k-1)}^{B(k)}.
double gyro_heading_increment(double roll_prev, double pitch_prev, const Eigen::Matrix3d& delta);

// Delta rotation from two body-rate samples (trapezoid), over dt seconds.
Eigen::Matrix3d rotation_from_rates(const Eigen::Vector3d& w_prev, const Eigen::Vector3d& w_cur,
                                    double dt);

class GyroYawCalibrator {
 public:
  struct Settings {
    double scale_initial = 1.0;
    double scale_sigma = 0.1;           // prior uncertainty of the scale
    double bias_sigma = 0.02;           // rad/s, prior uncertainty of the bias
    double scale_walk = 1e-4;           // per second
    double bias_walk = 1e-4;            // rad/s per sqrt(s)
    bool estimate = true;
  };
  GyroYawCalibrator() : GyroYawCalibrator(Settings{}) {}
  explicit GyroYawCalibrator(const Settings& s);
  void reset();
  // Calibrated gyro increment.
  double corrected(double dyaw_gyro, double dt) const { return scale_ * dyaw_gyro + bias_ * dt; }
  // Variance of the calibrated increment that comes from the calibration itself.
  double calibration_variance(double dyaw_gyro, double dt) const;
  // Learn from one visual increment of variance `visual_var` (rad^2).
  void observe(double dyaw_gyro, double dyaw_visual, double visual_var, double gyro_var, double dt);
  double scale() const { return scale_; }
  double bias() const { return bias_; }

 private:
  Settings s_;
  double scale_ = 1.0, bias_ = 0.0;
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Identity();
};

}  // namespace estimation::vo
