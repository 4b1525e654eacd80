#include "estimation/vo/floor_geometry.hpp"

#include <cmath>

namespace estimation::vo {

Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

FloorProjector::FloorProjector(const Eigen::Isometry3d& T_BS, double roll, double pitch,
                               double height, double yaw) {
  const Eigen::Matrix3d R_LB = rotation_rpy(roll, pitch, yaw);
  R_LS_ = R_LB * T_BS.linear();
  c_L_ = R_LB * T_BS.translation() + Eigen::Vector3d(0.0, 0.0, height);
}

bool FloorProjector::back_project(const Eigen::Vector2d& xn, Eigen::Vector2d& floor_xy) const {
  const Eigen::Vector3d d = R_LS_ * Eigen::Vector3d(xn.x(), xn.y(), 1.0);
  // The camera must be above the floor and the ray must go down to it.
  if (!(c_L_.z() > 0.0) || !(d.z() < -1e-9)) return false;
  const double lambda = -c_L_.z() / d.z();
  floor_xy = c_L_.head<2>() + lambda * d.head<2>();
  return floor_xy.allFinite();
}

bool FloorProjector::back_project(const Eigen::Vector2d& xn, Eigen::Vector2d& floor_xy,
                                  double& range) const {
  if (!back_project(xn, floor_xy)) return false;
  range = std::hypot((floor_xy - c_L_.head<2>()).norm(), c_L_.z());
  return std::isfinite(range);
}

bool FloorProjector::project(const Eigen::Vector2d& floor_xy, Eigen::Vector2d& xn) const {
  const Eigen::Vector3d p_S = R_LS_.transpose() * (Eigen::Vector3d(floor_xy.x(), floor_xy.y(), 0.0) - c_L_);
  if (!(p_S.z() > 1e-9)) return false;
  xn = p_S.head<2>() / p_S.z();
  return true;
}

double FloorProjector::axis_range() const {
  const Eigen::Vector3d axis = R_LS_.col(2);
  if (!(axis.z() < -1e-9) || !(c_L_.z() > 0.0)) return 0.0;
  return -c_L_.z() / axis.z();
}

}  // namespace estimation::vo
