#pragma once
// The laser's side of the fusion, run away from it: each scan, with the
// autopilot's attitude at the scan's time, goes through the laser odometer
// and the mirror-height estimator, and comes out as the two inputs the
// fusion takes (FusionCore::push_laser, push_mirror_height).
//
// The estimation loop does not run this (a scan match takes about 1 ms, up
// to 13 ms, more than the loop's period allows): the laser worker
// (estimation/loop/laser_odometry_worker) does, on its own thread, and the
// loop fuses its outputs when they come back, late but inside the lag.
// The fusion tests run it synchronously.
//
// Deterministic: the outputs depend only on the sequence of process() calls.
// No allocation after construction.
#include <array>

#include "estimation/fusion/fusion_core.hpp"

namespace estimation::fusion {

struct LaserOutputs {
  bool has_odometry = false;  // the laser source is enabled: `odometry` is this scan's increment
  bool has_height = false;    // the mirror heights are on: `height` is this scan's reading
  OdometryInput odometry;
  HeightInput height;
};

class LaserFrontEnd {
 public:
  // The laser odometer's and the mirrors' settings, and whether each source
  // is on, are the fusion's (FusionConfig::laser_odometer, mirror,
  // mirror_heights, enabled).
  explicit LaserFrontEnd(const FusionConfig& config);

  // One scan with the attitude at its time (roll, pitch [rad]). A malformed
  // scan (beam count out of range, non-finite angles) gives no outputs and
  // is counted.
  const LaserOutputs& process(const ScanInput& scan, double roll, double pitch);

  const laser::LaserOdometryResult& last_laser() const noexcept { return last_laser_; }
  const laser::HeightEstimate& last_height() const noexcept { return last_height_; }
  std::uint64_t invalid_scans() const noexcept { return invalid_; }
  // How many scans the laser odometer gave each reason (ok: matched and
  // valid; the others: refused, and why).
  std::uint64_t scans_with(laser::LaserReason reason) const noexcept {
    return reasons_[static_cast<std::size_t>(reason)];
  }

 private:
  bool odometry_on_, height_on_;
  laser::LaserOdometer laser_;
  laser::MirrorHeightEstimator mirror_;
  laser::LaserOdometryResult last_laser_{};
  laser::HeightEstimate last_height_{};
  TimeNs last_laser_valid_ = 0;
  std::uint64_t invalid_ = 0;
  std::array<std::uint64_t, laser::kLaserReasonCount> reasons_{};
  LaserOutputs out_;
};

// Whether a scan is well formed (what FusionCore::push_scan used to check).
bool well_formed(const ScanInput& scan);

}  // namespace estimation::fusion
