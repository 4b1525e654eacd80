#pragma once
// The sFly text format (the reference paper's datasets, ETH Zurich):
//   imu_<seq>.txt     t [s], accel xyz [m/s^2] (body; reads -9.8 on z in hover),
//                     gyro xyz [rad/s] (body, z up), roll pitch yaw [rad] (the
//                     header says degrees; the values are radians)
//   vicon_<seq>.txt   t [s], x y z [m], roll pitch yaw [rad], body rates xyz [rad/s]
//   imagesUndistort_<seq>.txt + imagesUndistort_<seq>/   optional frames
//   camIntrinsicDown.txt                                   3x3 K (undistorted images)
// Mapped onto Dataset as: attitude0 = IMU roll/pitch/yaw, height0 = Vicon z
// (as the paper), imu0 = gyro and specific force (the accelerometer negated),
// ground truth = Vicon pose. Both yaw series are repaired (see angle_repair.hpp;
// ReadOptions::repair_angles turns it off) and each repair is listed in
// Dataset::repairs with its count and spans.
#include <string>

#include "hal/replay/dataset.hpp"

namespace hal::replay {

// The downward camera's mounting when the dataset does not say: optical axis
// down, image x to the vehicle's right, image y to its back.
Eigen::Isometry3d sfly_default_T_BS();

// `path` is the folder; `sequence` e.g. "1loopDown" (empty: the one imu_*.txt there).
// Without an images list the dataset has no frames (the log alone).
kit::Result<Dataset> read_sfly(const std::string& path, const std::string& sequence = "",
                                const ReadOptions& options = {});

}  // namespace hal::replay
