#pragma once
// Where a downward image lies on the floor: the camera's pose in W from the
// capture's pose and the camera's mounting, and a flat floor at z = 0
// (DESIGN.md). The calibration is the vehicle description's camera
// (firmware/vehicles/*.yaml: intrinsics, distortion, T_BS), handed in by
// the caller.
#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hal/kit/camera_model.hpp"
#include "payload/catalog/capture.hpp"

namespace payload::catalog {

struct DownCamera {
  hal::kit::CameraModel model;
  Eigen::Isometry3d T_BS = Eigen::Isometry3d::Identity();  // camera pose in the body frame
};

// T_WB of a capture: R = Rz(yaw) Ry(pitch) Rx(roll), translation = position.
Eigen::Isometry3d body_pose(const CaptureRecord& record);

// True if the floor point (x, y, 0) is imaged inside the picture taken from
// T_WB: in front of the camera, within the field of view the image's
// corners span (so a strong lens distortion cannot fold a point from outside
// back in), and projecting inside the pixel grid.
bool sees_floor_point(const DownCamera& camera, const Eigen::Isometry3d& T_WB, const Eigen::Vector2d& floor_point);
// The same for any point of W (a wall's, hold_footprint.hpp): whether it is
// hidden behind another surface is the caller's to know.
bool sees_point(const DownCamera& camera, const Eigen::Isometry3d& T_WB, const Eigen::Vector3d& point_W);

// The footprint's corners (x, y on the floor) where the rays through the
// four corner pixels meet z = 0, in the order top-left, top-right,
// bottom-right, bottom-left; false if a corner's ray does not go down to it.
bool floor_footprint(const DownCamera& camera, const Eigen::Isometry3d& T_WB, std::array<Eigen::Vector2d, 4>& corners);

// The directions in W of the rays through the four corner pixels' outer
// corners (the order above) and the camera's centre in W; false if the
// calibration cannot undistort a corner.
bool corner_rays(const DownCamera& camera, const Eigen::Isometry3d& T_WB, std::array<Eigen::Vector3d, 4>& rays_W,
                 Eigen::Vector3d& centre_W);

// Where the ray through the principal point (the image's centre of
// projection) meets the floor; false if it does not go down to it.
bool centre_floor_point(const DownCamera& camera, const Eigen::Isometry3d& T_WB, Eigen::Vector2d& point);

// Area of a simple polygon (corners in order, either way round) [m^2].
double polygon_area(const std::array<Eigen::Vector2d, 4>& corners);
double polygon_area(const std::vector<Eigen::Vector2d>& corners);
// The same with its sign: positive when the corners run counter-clockwise.
double polygon_signed_area(const std::vector<Eigen::Vector2d>& corners);
// The intersection of two convex quadrilaterals (a clipped by b's edges,
// Sutherland-Hodgman), counter-clockwise when b is; empty when they do not overlap.
std::vector<Eigen::Vector2d> intersection(const std::array<Eigen::Vector2d, 4>& a, const std::array<Eigen::Vector2d, 4>& b);
// The same for convex polygons of any number of corners (a wall's footprint: hold_footprint.hpp).
std::vector<Eigen::Vector2d> intersection(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);
// Its area [m^2].
double overlap_area(const std::array<Eigen::Vector2d, 4>& a, const std::array<Eigen::Vector2d, 4>& b);
double overlap_area(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

}  // namespace payload::catalog
