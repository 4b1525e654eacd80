#include "estimation/fusion/laser_front_end.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace estimation::fusion {

bool well_formed(const ScanInput& in) {
  return in.count >= 0 && in.count <= laser::kMaxBeams && std::isfinite(in.angle_min) &&
         std::isfinite(in.angle_increment) && std::abs(in.angle_increment) < 1.0;
}

LaserFrontEnd::LaserFrontEnd(const FusionConfig& config)
    : odometry_on_(config.enabled[static_cast<std::size_t>(Source::laser)]),
      height_on_(config.mirror_heights && config.enabled[static_cast<std::size_t>(Source::mirror_height)]),
      laser_(config.laser_odometer),
      mirror_(config.mirror) {}

const LaserOutputs& LaserFrontEnd::process(const ScanInput& in, double roll, double pitch) {
  out_.has_odometry = out_.has_height = false;
  if (!well_formed(in)) {
    ++invalid_;
    return out_;
  }
  const int n = std::max(0, std::min(in.count, laser::kMaxBeams));
  const laser::ScanView view{in.t, std::span<const float>(in.ranges.data(), static_cast<std::size_t>(n)),
                             in.angle_min, in.angle_increment};
  if (height_on_) {
    last_height_ = mirror_.process(view, roll, pitch);
    HeightInput& hi = out_.height;
    hi.t = in.t;
    // A reading the estimator's own gate refused (an obstacle under the
    // vehicle, or a step of floor level) is still a good range: it goes to the
    // fusion as a measurement with that reason in `detail`, and the fusion,
    // whose prediction has the IMU, tells a plate (a floor step the vertical
    // velocity does not explain: FusionConfig::floor_step_min) from motion.
    // (Before, it went as invalid: five in a row took the heights out, and
    // the readings after the estimator's reset were fused as a dip.)
    hi.valid = last_height_.sectors_used > 0;
    hi.height = last_height_.raw_height;
    hi.detail = static_cast<std::uint8_t>(last_height_.reason);
    out_.has_height = true;
  }
  if (odometry_on_) {
    last_laser_ = laser_.process(view, roll, pitch);
    const auto reason = static_cast<std::size_t>(last_laser_.reason);
    if (reason < reasons_.size()) ++reasons_[reason];
    OdometryInput& oi = out_.odometry;
    oi.t = in.t;
    oi.t_prev = last_laser_valid_;
    oi.valid = last_laser_.valid;
    oi.restart = last_laser_.reason == laser::LaserReason::first_scan;
    // An increment runs from the scan the odometer last chained on: its
    // last valid scan, or a scan it refused since (a refused scan that had
    // enough points becomes the odometer's keyframe at the predicted pose, so
    // the next match measures the motion from it, one period). The fusion
    // clones at every chain start, so t_prev names the scan the increment
    // truly starts from. (Before, a refused scan was no chain start and the
    // next increment, one period's motion, was compared with two periods'
    // prediction: DS1 without camera and tracker, ATE 0.478 m.) A scan with
    // too few points is not kept: the chain stays where it was.
    const bool keyed = last_laser_.new_keyframe;
    oi.chain_start = oi.valid || oi.restart || keyed;
    oi.detail = static_cast<std::uint8_t>(last_laser_.reason);
    oi.dx = last_laser_.increment.x;
    oi.dy = last_laser_.increment.y;
    oi.dyaw = last_laser_.increment.yaw;
    oi.covariance = last_laser_.increment_covariance;
    if (oi.chain_start) last_laser_valid_ = in.t;
    out_.has_odometry = true;
  }
  return out_;
}

}  // namespace estimation::fusion
