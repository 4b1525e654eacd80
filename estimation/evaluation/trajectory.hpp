#pragma once
// Trajectories for evaluation, and the TUM text format that evo and
// rpg_trajectory_evaluation read: one pose per line,
//   timestamp tx ty tz qx qy qz qw      (seconds, metres, unit quaternion of R_WB)
// '#' lines are comments.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "hal/kit/result.hpp"
#include "hal/time.hpp"

namespace estimation::evaluation {

using TimeNs = hal::TimeNs;

struct StampedPose {
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};
using Trajectory = std::vector<StampedPose>;

// Yaw of R = Rz(yaw) Ry(pitch) Rx(roll), and a pose from x, y, z, roll, pitch, yaw.
double yaw_of(const Eigen::Quaterniond& q);
StampedPose pose_from_xyz_rpy(TimeNs t, double x, double y, double z, double roll, double pitch, double yaw);

// Written with nanosecond resolution (9 decimals). The error names the file
// (code io).
hal::kit::Status write_tum(const std::string& path, const Trajectory& trajectory);

// The trajectory, or an error "file:line: reason" whose line() is the
// offending line (0: the file itself; code not_found when it cannot be
// opened, invalid_data for a malformed line).
hal::kit::Result<Trajectory> read_tum(const std::string& path);

}  // namespace estimation::evaluation
