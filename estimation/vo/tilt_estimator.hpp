#pragma once
// Correction of a biased roll/pitch from the images (onboard mode).
//
// With the true attitude, the floor points of two frames map onto each other
// by a rigid planar motion. A roll/pitch error breaks that in two ways, and
// the estimator measures both from the rigid-fit residual of a pair's inliers
// (the rigid motion, and the height-noise scale, re-solved in closed form for
// every candidate: variable projection):
// - an error common to both frames tilts the assumed floor against the real
//   one; once the camera translates the mapped points no longer fit a rigid
//   motion (the floor normal in the inter-frame homography). Weak: it grows
//   with the baseline, a few centimetres per frame.
// - a change of the error between the frames is a rotation of one camera
//   against the other, which bends the floor quadratically towards the image
//   edges (the homography's projective terms) whether or not the camera moves.
//   Strong, and it is what reaches the position: a change d of the fed error
//   between two frames shifts the floor under the camera by height * d (4 cm
//   for 1.4 degrees at 1.6 m), an increment error that the rigid fit cannot
//   see.
// Shared mode (`per_frame` false) corrects both frames of a pair alike with a
// random-walk Kalman filter over the common steps: the change between frames
// is left in. Per-frame mode gives each frame its own correction: one Kalman
// step over the pair (the anchor's correction and the new frame's, the fed
// error's walk between them), of which the new frame's is kept. A pair
// without translation (a turn on the spot, a hover) cannot see the floor's
// normal: it holds the anchor's correction and measures only the change, with
// the anchor's error counted in the change's gain (observe_held). The step's
// information is the pair's geometry over a match noise of at least
// Settings::min_match_sigma, set per frame from the image's texture SNR.
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace estimation::vo {

struct TiltFrame {
  double roll = 0.0, pitch = 0.0, height = 0.0;  // as fed
};

class TiltEstimator {
 public:
  struct Settings {
    double max_correction = 0.08;     // rad, per axis
    double walk_sigma = 0.015;        // rad / sqrt(s) (AttitudeAidConfig, docs/vo.md)
    double prior_sigma = 0.05;        // rad
    double min_translation = 0.002;   // m per frame; below, the pair holds no information on the common error
    double step_variance_inflation = 1.0;  // the common step's variance from the fit residual, times this
    double max_scale_change = 0.0;    // as MsacConfig::max_scale_change: scale fitted before the rigid fit
    bool per_frame = false;           // each frame its own correction (see above)
    double relative_step_variance_inflation = 1.0;  // per-frame mode: the change's variance, times this
    // Per-frame mode: the least noise of a match, in normalised image units
    // (times the height on the floor): the pair's information is its geometry
    // (the Jacobian) over at least this noise, however well the points fit.
    double min_match_sigma = 0.0;
  };
  TiltEstimator() : TiltEstimator(Settings{}) {}
  explicit TiltEstimator(const Settings& s);
  void reset();

  // One frame pair's inlier matches (normalised undistorted coordinates),
  // `prev` being the anchor, back-projected with correction() on entry.
  // On return correction() is the new frame's (per-frame mode) or the next
  // pair's (shared mode). Returns false when the pair added no information
  // (the correction then carries over, its variance grown by the walk).
  bool observe(const Eigen::Isometry3d& T_BS, const TiltFrame& prev, const TiltFrame& cur,
               std::span<const Eigen::Vector2d> xn_prev, std::span<const Eigen::Vector2d> xn_cur,
               double dt);

  // Correction to add to the fed roll and pitch.
  const Eigen::Vector2d& correction() const { return delta_; }
  // Per-frame mode: the anchor's correction as revised by the last pair. The
  // pair's motion is solved with this one and correction(), so that a revision
  // of the common error, seen by both frames alike, does not move the
  // position: only the change between the frames does.
  const Eigen::Vector2d& pair_anchor_correction() const { return pair_prev_; }
  const Eigen::Matrix2d& covariance() const { return P_; }
  const Settings& settings() const { return s_; }
  // Per-frame mode: the least match noise (Settings::min_match_sigma), set
  // per frame by the caller from the image's own noise.
  void set_min_match_sigma(double sigma) { s_.min_match_sigma = sigma; }
  // Per-frame mode: whether the last pair held the common error at its prior
  // (no translation: the floor's normal not observable from the pair).
  bool held_common() const { return held_; }

 private:
  bool observe_shared(const Eigen::Isometry3d& T_BS, const TiltFrame& prev, const TiltFrame& cur,
                      std::span<const Eigen::Vector2d> xp, std::span<const Eigen::Vector2d> xc, double dt);
  bool observe_per_frame(const Eigen::Isometry3d& T_BS, const TiltFrame& prev, const TiltFrame& cur,
                         std::span<const Eigen::Vector2d> xp, std::span<const Eigen::Vector2d> xc, double dt);
  // Per-frame mode, a pair without translation: the anchor's correction held
  // (see the .cpp). info and x in the (common, change) basis; Q the walk.
  bool observe_held(const Eigen::Matrix4d& info, const Eigen::Vector4d& x, const Eigen::Matrix2d& Q);

  Settings s_;
  Eigen::Vector2d delta_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d pair_prev_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Identity();
  bool held_ = false;
  // Scratch, sized once at construction: the back-projections and residuals
  // of the finite-difference Jacobian.
  std::vector<Eigen::Vector2d> fp0_, fc0_, fp1_, fc1_, work_;
  std::vector<double> r_[5];
};

}  // namespace estimation::vo
