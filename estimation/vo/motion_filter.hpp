#pragma once
// The constant-acceleration Kalman filter of the paper's equation 12.
// State (vx, vy, vyaw, ax, ay, ayaw); measurement the frame's increment
// (dx, dy, dyaw) = dt * velocity. A, H, Q and R are block-diagonal per axis,
// so the filter runs as three independent 2-state filters: the same numbers
// as the 6-state form, with no 6x6 algebra.
#include <array>

#include <Eigen/Core>

namespace estimation::vo {

class ConstantAccelerationFilter {
 public:
  struct Noise {
    double jerk_psd_xy = 4.0;   // (m/s^3)^2 s
    double jerk_psd_yaw = 8.0;  // (rad/s^3)^2 s
  };
  ConstantAccelerationFilter() = default;
  explicit ConstantAccelerationFilter(const Noise& noise) : noise_(noise) {}

  void reset();
  bool initialised() const { return initialised_; }
  // Propagate by dt (s) without a measurement.
  void predict(double dt);
  // Propagate by dt, then update with the increment over dt and its variances.
  // The first measurement initialises the velocity (acceleration zero).
  void update(double dt, const Eigen::Vector3d& increment, const Eigen::Vector3d& variance);

  Eigen::Vector3d velocity() const { return {axis_[0].x(0), axis_[1].x(0), axis_[2].x(0)}; }
  Eigen::Vector3d acceleration() const { return {axis_[0].x(1), axis_[1].x(1), axis_[2].x(1)}; }
  Eigen::Vector3d velocity_variance() const {
    return {axis_[0].P(0, 0), axis_[1].P(0, 0), axis_[2].P(0, 0)};
  }

 private:
  struct Axis {
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    Eigen::Matrix2d P = Eigen::Matrix2d::Identity();
  };
  static void predict_axis(Axis& a, double dt, double q);
  static void update_axis(Axis& a, double dt, double z, double r);
  Noise noise_{};
  std::array<Axis, 3> axis_{};
  bool initialised_ = false;
};

}  // namespace estimation::vo
