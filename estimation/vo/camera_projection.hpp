#pragma once
// Pinhole + radial-tangential distortion on points (never whole images).
// Normalised coordinates are (x/z, y/z) of a point in the camera frame S.
#include <Eigen/Core>

#include "estimation/vo/ground_plane_odometer.hpp"

namespace estimation::vo {

// Normalised undistorted -> normalised distorted (the plumb-bob model).
Eigen::Vector2d distort_normalized(const CameraModel& cam, const Eigen::Vector2d& xn);

// Normalised distorted -> normalised undistorted, by fixed-point iteration
// (Newton steps on the distortion map); converges in a few steps for the
// distortions of real lenses. Returns false if it did not converge.
bool undistort_normalized(const CameraModel& cam, const Eigen::Vector2d& xd,
                          Eigen::Vector2d& xn);

// Pixel (distorted, as seen in the image) -> normalised undistorted.
bool pixel_to_normalized(const CameraModel& cam, const Eigen::Vector2d& px,
                         Eigen::Vector2d& xn);

// Normalised undistorted -> pixel (distorted).
Eigen::Vector2d normalized_to_pixel(const CameraModel& cam, const Eigen::Vector2d& xn);

// A point in the camera frame -> pixel; false if it is not in front of the camera.
bool project(const CameraModel& cam, const Eigen::Vector3d& p_S, Eigen::Vector2d& px);

// Mean focal length, for converting image distances to floor distances.
inline double mean_focal(const CameraModel& cam) { return 0.5 * (cam.fu + cam.fv); }

// True if the model is usable (positive focal lengths and image size, finite values).
bool is_valid(const CameraModel& cam);

}  // namespace estimation::vo
