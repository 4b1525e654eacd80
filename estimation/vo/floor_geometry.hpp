#pragma once
// Back-projection of undistorted image points onto the floor (z = 0 in W).
//
// A frame's "level frame" L has its origin at the body origin's floor point
// (x, y of B; z = 0 on the floor), z up and, by default, the heading of the
// body (yaw left out). Floor points of two frames in their own level frames
// are then related by the planar motion of the body (see motion_solver.hpp).
// The extrinsic T_BS is general: any camera position and orientation in B.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace estimation::vo {

// R = Rz(yaw) Ry(pitch) Rx(roll), as everywhere in the project.
Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw);
// Yaw of a rotation written as Rz(yaw) Ry(pitch) Rx(roll).
double yaw_of(const Eigen::Matrix3d& R);

class FloorProjector {
 public:
  FloorProjector() = default;
  // height: body origin above the floor (m). yaw defaults to 0: the level frame
  // then carries the body's heading.
  FloorProjector(const Eigen::Isometry3d& T_BS, double roll, double pitch, double height,
                 double yaw = 0.0);

  // Normalised undistorted camera coordinates -> floor point (x, y) in L.
  // False when the ray does not reach the floor in front of the camera.
  bool back_project(const Eigen::Vector2d& xn, Eigen::Vector2d& floor_xy) const;
  // Same, also returning the range from the camera to the floor point (m).
  bool back_project(const Eigen::Vector2d& xn, Eigen::Vector2d& floor_xy, double& range) const;
  // Floor point (x, y, 0) in L -> normalised undistorted coordinates.
  bool project(const Eigen::Vector2d& floor_xy, Eigen::Vector2d& xn) const;

  const Eigen::Matrix3d& R_LS() const { return R_LS_; }
  const Eigen::Vector3d& camera_in_L() const { return c_L_; }
  // Distance from the camera centre to the floor along the optical axis (m);
  // <= 0 when the optical axis does not meet the floor.
  double axis_range() const;

 private:
  Eigen::Matrix3d R_LS_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d c_L_ = Eigen::Vector3d::Zero();
};

}  // namespace estimation::vo
