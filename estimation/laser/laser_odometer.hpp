#pragma once
// Scan-matching laser odometry: x, y and yaw of the body in the odometry frame
// (the level body frame of the first scan), from consecutive scans matched
// against a keyframe (matching every scan to the previous one would add each
// scan's noise to the drift; a keyframe is kept until the vehicle has moved
// enough that overlap falls).
//
// Each result says whether it is a measurement and, if not, why; and when a
// long wall leaves one direction unobservable it says so and its covariance
// grows along that direction. No allocation after construction.
#include <cstdint>

#include <Eigen/Core>

#include "estimation/laser/scan_matcher.hpp"
#include "estimation/laser/scan_points.hpp"

namespace estimation::laser {

enum class LaserReason : std::uint8_t {
  ok,
  first_scan,          // the first scan: it becomes the keyframe, pose is the start pose
  too_few_points,      // not enough valid ranges (a blocked or unplugged scanner)
  no_overlap,          // too few correspondences with the keyframe
  not_converged,       // ICP did not settle
  bad_residual,        // settled, but the residual is too large (moving clutter, wrong match)
  jump,                // the match is far from the motion prediction
};
inline constexpr int kLaserReasonCount = 7;
static_assert(static_cast<int>(LaserReason::jump) + 1 == kLaserReasonCount, "a reason added: count it");
const char* to_string(LaserReason reason);

struct LaserOdometerConfig {
  ScanGeometry geometry;
  MatcherConfig matcher;
  // Beams used for matching (inclusive; -1: to the end of the scan). Leave
  // out the mirror-deflected sectors: they look at the floor, not the walls.
  int first_beam = 0;
  int last_beam = -1;
  int min_points = 40;
  double min_overlap = 0.5;          // fraction of the current scan's points that fit the keyframe
  double max_rms = 0.05;             // [m]
  double max_jump_m = 0.5;           // from the prediction, per scan
  double max_jump_rad = 0.35;
  double keyframe_distance = 0.3;    // [m] from the keyframe
  double keyframe_angle = 0.17;      // [rad]
  double keyframe_overlap = 0.75;    // new keyframe when the fitting fraction drops below
  // [m/s] With it (> 0), a match whose increment is faster than this is
  // refused (`jump`), and the motion prediction is a velocity (the last
  // increment over its time, scaled to the time since) that never runs
  // faster. Without it, in the hold's web frames (every 0.85 m) a prediction
  // that had crept to a frame's spacing per scan matched the next frame on
  // every scan and held itself there, 8.5 m/s while the vehicle hovered: the
  // fusion refused every such scan, and a landing that lost the camera near
  // the floor had no x-y source left (issue 17's runaway, docs/fusion.md).
  // 3 m/s (the missions fly at most 2, control::MissionLimits::max_speed) is
  // 0.3 m a scan at 10 Hz, under half the frames' spacing, so a prediction
  // can no longer fall into the next frame. Off (0: the last increment
  // again, per scan, unbounded) by default: flown with the fusion's defaults
  // it ended that runaway but the tracker-lost row was worse (24 seeds,
  // landed within 0.15 m 18 against 24); with the fusion's candidate
  // (publish_through_camera, the camera's model calibrated) it made the
  // candidate's row the best measured. hil_tables --laser-max-speed.
  double max_speed = 0.0;
};

struct LaserOdometryResult {
  bool valid = false;
  LaserReason reason = LaserReason::first_scan;
  TimeNs t = 0;
  Pose2 pose;                                   // body in the odometry frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of pose (x, y, yaw), grows with distance
  // Since the previous valid scan, in its body frame; after a refused match,
  // since the refused scan (it became the keyframe at the predicted pose).
  Pose2 increment;
  // A conservative bound: the sum of this and the previous match's covariance
  // (both are relative to keyframes, so consecutive increments are correlated).
  Eigen::Matrix3d increment_covariance = Eigen::Matrix3d::Zero();
  int points = 0;
  int correspondences = 0;
  double overlap = 0.0;
  double rms_residual = 0.0;
  int iterations = 0;
  bool degenerate = false;
  double information_ratio = 1.0;    // the match's (MatchResult)
  double weakest_information = 0.0;  // the match's, in points' worth (MatchResult)
  Eigen::Vector2d unobservable_direction = Eigen::Vector2d::Zero();  // unit, odometry frame
  bool new_keyframe = false;
};

class LaserOdometer {
 public:
  explicit LaserOdometer(LaserOdometerConfig config = {});

  // roll, pitch: the body's attitude at the scan time [rad].
  LaserOdometryResult process(const ScanView& scan, double roll, double pitch);
  // Starts again from `pose` with the next scan as the keyframe.
  void reset(const Pose2& pose = {});

  const LaserOdometerConfig& config() const noexcept { return config_; }

 private:
  void take_keyframe(const Pose2& pose, const Eigen::Matrix3d& covariance);
  // The prediction's increment from last_pose_ to a scan at t (max_speed bounds it).
  Pose2 predicted_increment(TimeNs t) const;

  LaserOdometerConfig config_;
  ScanMatcher matcher_;
  LevelPoints current_;
  Pose2 start_pose_;
  bool has_keyframe_ = false;
  Pose2 keyframe_pose_;
  Eigen::Matrix3d keyframe_cov_ = Eigen::Matrix3d::Zero();
  Pose2 last_pose_;
  Eigen::Matrix3d last_cov_ = Eigen::Matrix3d::Zero();
  // The motion prediction: the last increment measured (in the body frame),
  // over the time it took; a new scan's prediction is it scaled to the time
  // since last_pose_, at most max_speed (when set; else the last increment
  // again, per scan). (Along a direction the match can
  // hardly measure, a long wall, the increment is mostly the prediction given
  // back by the matcher's prior, so it can creep: issue 17, 0.03 -> 0.85 m a
  // scan in 7 s. Leaving that direction out of the prediction stopped the
  // creep but lost the velocity along walls the frames half measure, and
  // flew worse: docs/fusion.md.)
  Pose2 velocity_increment_;
  TimeNs velocity_dt_ = 0;
  Eigen::Matrix3d last_match_cov_ = Eigen::Matrix3d::Zero();
  TimeNs last_t_ = 0;  // the time of last_pose_
};

}  // namespace estimation::laser
