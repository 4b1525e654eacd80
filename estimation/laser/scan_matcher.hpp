#pragma once
// Point-to-line ICP between two level scans, for laser odometry in a hold:
// the reference scan is prepared once (a grid for nearest-neighbour look-ups,
// a line normal per point where its neighbours are straight), then any number
// of scans are matched against it.
//
// It says what it cannot see: along a long straight wall (or between two
// parallel ones) translation along the wall is unobservable; the match then
// reports `degenerate`, the direction it could not measure, and a covariance
// that is large along it, and keeps the initial guess in that direction (a
// weak prior) rather than sliding along the wall. A direction held by only a
// few points (a short edge, a pipe) is reported the same way.
//
// No allocation after construction: everything is sized by kMaxBeams.
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "estimation/laser/scan_points.hpp"

namespace estimation::laser {

// A planar rigid motion: p' = R(yaw) p + t.
struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};
Pose2 compose(const Pose2& a, const Pose2& b);  // a then b (b expressed in a's frame)
Pose2 inverse(const Pose2& a);
Pose2 between(const Pose2& a, const Pose2& b);  // inverse(a) * b

struct MatcherConfig {
  double grid_cell = 0.25;           // [m] nearest-neighbour grid of the reference
  double max_correspondence = 0.5;   // [m] first iteration; shrinks to min_correspondence
  double min_correspondence = 0.12;  // [m]
  double huber = 0.03;               // [m] residuals beyond this are down-weighted
  double trim_sigmas = 4.0;          // residuals beyond this many robust sigmas are dropped
  double min_trim = 0.02;            // [m] but never tighter than this
  int max_iterations = 40;
  // [m or rad]: a tenth of a millimetre is far below what one scan can resolve
  // (about sigma / sqrt(points), 0.5 mm for 5 mm residuals), and below it
  // correspondences flipping at the trimming threshold make hard cycles.
  double converged_step = 1e-4;
  double normal_radius = 0.2;        // [m] neighbours that define a point's line
  double max_planarity = 0.05;       // smallest/largest eigenvalue below this: a line
  double prior_weight = 0.01;        // [1/m^2, 1/rad^2] pull towards the initial guess (vs ~1 per point)
  double degeneracy_ratio = 0.01;    // weakest/strongest translation information
  // A direction pinned by fewer points' worth of line residuals than this is
  // not measured either, whatever the ratio: a wall seen end-on, a pipe or a
  // frame edge lets the match slide to a wrong fit along the wall while its
  // residual-based covariance claims a centimetre (the hold's flights: of the
  // matches 5 cm or more off the truth, 79 of 84 had fewer than 20, against
  // a quarter of the good ones; docs/fusion.md).
  double min_direction_information = 20.0;
  double min_sigma = 0.01;           // [m] floor of the per-point noise used in the covariance
  double unobservable_variance = 100.0;  // [m^2] reported along a degenerate direction
};

struct MatchResult {
  bool converged = false;
  Pose2 motion;                        // maps current-scan points into the reference frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (x, y, yaw)
  int correspondences = 0;             // at the final iteration (points that constrained the match)
  int inliers = 0;                     // residuals kept by the final iteration's trimming
  double rms_residual = 0.0;           // [m] over the kept residuals
  int iterations = 0;
  bool degenerate = false;             // one translation direction unobservable
  Eigen::Vector2d unobservable_direction = Eigen::Vector2d::Zero();  // unit, reference frame
  double information_ratio = 1.0;      // weakest / strongest translation information
  // The translation information along the weakest direction, rotation
  // marginalised, in points' worth (each fully weighted line residual adds
  // its normal's projection squared, at most 1): how many points pin the
  // match down along that direction.
  double weakest_information = 0.0;
};

class ScanMatcher {
 public:
  explicit ScanMatcher(MatcherConfig config = {});

  // Prepares `reference` (copied) for matching; O(n).
  void set_reference(const LevelPoints& reference);
  bool has_reference() const noexcept { return ref_count_ > 0; }
  int reference_size() const noexcept { return ref_count_; }

  MatchResult match(const LevelPoints& current, const Pose2& initial_guess) const;

  const MatcherConfig& config() const noexcept { return config_; }

 private:
  struct Candidate {
    int index = -1;
    bool line = false;  // point-to-line (else point-to-point)
  };
  // The reference line nearest to q within radius (the line through a
  // reference point, within the reach of the points it was fitted on); with
  // allow_point, the nearest point when no line is near.
  Candidate correspondence(const Eigen::Vector2d& q, double radius, bool allow_point) const;

  static constexpr int kGridMax = 96;  // cells per side (96 * 0.25 m = 24 m)
  MatcherConfig config_;
  int ref_count_ = 0;
  int normal_count_ = 0;
  std::array<Eigen::Vector2d, kMaxBeams> ref_;
  std::array<Eigen::Vector2d, kMaxBeams> normal_;
  std::array<bool, kMaxBeams> has_normal_{};
  std::array<double, kMaxBeams> line_reach_{};
  // Grid as a counting sort: cell c holds sorted_[cell_start_[c] .. cell_start_[c + 1]).
  Eigen::Vector2d grid_origin_ = Eigen::Vector2d::Zero();
  double cell_ = 0.25;
  int grid_w_ = 0, grid_h_ = 0;
  std::array<std::int32_t, kGridMax * kGridMax + 1> cell_start_{};
  std::array<std::int16_t, kMaxBeams> sorted_{};
};

}  // namespace estimation::laser
