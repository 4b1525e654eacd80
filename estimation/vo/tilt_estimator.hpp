#pragma once
// Correction of a biased roll/pitch from the images (onboard mode).
//
// With the true attitude, the floor points of two frames map onto each other
// by a rigid planar motion. With roll/pitch off by (dr, dp), the assumed floor
// is tilted against the real one and, once the camera translates, the mapped
// points no longer fit a rigid motion (the inter-frame homography holds the
// floor normal). Each frame gives a Gauss-Newton step for (dr, dp) that
// minimises the rigid-fit residual (the rigid motion is re-solved in closed
// form for every candidate: variable projection), with its information; a
// random-walk Kalman filter accumulates the steps over frames.
#include <span>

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
    double min_translation = 0.002;   // m per frame; below, the frame holds no tilt information
    double step_variance_inflation = 1.0;  // the step's variance from the fit residual, times this
    double max_scale_change = 0.0;    // as MsacConfig::max_scale_change: scale fitted before the rigid fit
  };
  TiltEstimator() : TiltEstimator(Settings{}) {}
  explicit TiltEstimator(const Settings& s);
  void reset();

  // One frame pair's inlier matches (normalised undistorted coordinates).
  // Returns false when the frame added no information.
  bool observe(const Eigen::Isometry3d& T_BS, const TiltFrame& prev, const TiltFrame& cur,
               std::span<const Eigen::Vector2d> xn_prev, std::span<const Eigen::Vector2d> xn_cur,
               double dt);

  // Correction to add to the fed roll and pitch.
  const Eigen::Vector2d& correction() const { return delta_; }
  const Eigen::Matrix2d& covariance() const { return P_; }

 private:
  Settings s_;
  Eigen::Vector2d delta_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d P_ = Eigen::Matrix2d::Identity();
};

}  // namespace estimation::vo
