#pragma once
// Height above the floor from the scanner's two mirror-deflected beam sectors.
//
// On the vehicle two small mirrors deflect the beams at the ends of the
// scanner's field of view towards the floor. Each deflected beam is modelled
// as a ray in the body frame (origin o_k, unit direction d_k, both from
// configuration, as the step ranges are); a range r on it puts the floor at
// z = (R_tilt (o_k + r d_k)).z below the body, so the height is minus that.
//
// Per scan, each sector's readings are reduced to a robust value (median,
// then the readings within a MAD gate); two sectors that disagree mean one is
// seeing a frame or clutter, and the one that agrees with the filter's
// prediction wins. A constant-velocity Kalman filter with an innovation gate
// smooths the result and rejects short obstacles under the vehicle; a step
// that persists (a real change of floor level, or a filter that was wrong) is
// accepted after a few scans with a reset. No allocation.
#include <cstdint>

#include <Eigen/Core>

#include "estimation/laser/scan_points.hpp"

namespace estimation::laser {

struct MirrorSector {
  int first_beam = 0;  // inclusive step range of the sector in the scan
  int last_beam = 0;
  Eigen::Vector3d origin_B = Eigen::Vector3d::Zero();              // where the deflected ray starts [m]
  Eigen::Vector3d direction_B = Eigen::Vector3d(0.0, 0.0, -1.0);   // unit, body frame
  // The beam's path from the scanner to the mirror is part of the range the
  // scanner reports; this much is subtracted before the ray starts.
  double range_offset = 0.0;
};

struct MirrorHeightConfig {
  MirrorSector sector[2];
  double min_range = 0.05, max_range = 5.5;  // [m] valid raw ranges
  int min_readings = 3;                      // per sector
  double mad_gate = 3.0;                     // readings beyond this many MADs of the median are dropped
  double min_spread = 0.005;                 // [m] floor of a sector's spread
  // [m] two sectors closer than this agree (averaged); farther apart they see
  // different floors and the one nearer the prediction is kept. 2 cm, the
  // fusion's floor_step_min: a sector's mean errs by 2-3 mm, so sectors that
  // differ by more see a plate's edge between them, and their average would
  // cut the plate's step in two halves that each may pass under the fusion's
  // floor-step rule and be fused (before, 8 cm: the renders' 5.5 and 8.3 cm
  // plates came in as two half steps; issue 17 part 5, docs/fusion.md).
  // ... or within agreement_sigmas times the noise of their difference,
  // when that is larger (high up: 1.2 cm at 1.5 m, 4 cm at 4 m on the
  // simulated URG), lest noise alone part them.
  double sector_agreement = 0.02;
  double agreement_sigmas = 4.0;
  double process_accel = 1.0;                // [m/s^2] white-acceleration density of the filter
  double initial_speed_sigma = 0.5;          // [m/s] vertical speed uncertainty at a (re)start
  double gate_sigma = 4.0;                   // innovation gate
  double min_gate = 0.10;                    // [m] never gate tighter than this
  int accept_after = 5;                      // consecutive gated scans that force a reset
  double max_dt = 0.5;                       // [s] a longer gap restarts the filter
};

enum class HeightReason : std::uint8_t {
  ok,
  no_readings,         // neither sector had enough valid readings
  gated,               // the reading disagreed with the filter (an obstacle under the vehicle); prediction only
  reset,               // a persistent step was accepted: the filter restarted there
};
const char* to_string(HeightReason reason);

struct HeightEstimate {
  bool valid = false;          // a measurement went into this estimate
  HeightReason reason = HeightReason::no_readings;
  TimeNs t = 0;
  double height = 0.0;         // [m] body origin above the floor (filtered)
  double vertical_speed = 0.0; // [m/s]
  double sigma = 0.0;          // [m] of height
  double raw_height = 0.0;     // [m] this scan's combined reading (when valid)
  int sectors_used = 0;        // 0, 1 or 2
  bool sectors_disagree = false;
  int readings[2] = {0, 0};    // valid readings per sector after the MAD gate
  double sector_height[2] = {0.0, 0.0};
};

struct HeightCounters {
  std::uint64_t scans = 0;
  std::uint64_t no_readings = 0;
  std::uint64_t gated = 0;
  std::uint64_t resets = 0;
  std::uint64_t disagreements = 0;
  std::uint64_t outlier_readings = 0;  // single readings dropped by the MAD gate
};

class MirrorHeightEstimator {
 public:
  explicit MirrorHeightEstimator(MirrorHeightConfig config);

  HeightEstimate process(const ScanView& scan, double roll, double pitch);
  void reset();

  const HeightCounters& counters() const noexcept { return counters_; }
  const MirrorHeightConfig& config() const noexcept { return config_; }

 private:
  // Robust height from one sector; false when it has too few readings.
  bool sector_height(const ScanView& scan, const MirrorSector& s, const Eigen::Matrix3d& R, double& h,
                     double& spread, int& used);

  MirrorHeightConfig config_;
  HeightCounters counters_;
  bool initialised_ = false;
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();  // height, vertical speed
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Zero();
  TimeNs last_t_ = 0;
  int gated_in_a_row_ = 0;
  double held_gate_ = 0.0;
};

}  // namespace estimation::laser
