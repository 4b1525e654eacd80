#pragma once
// MSAC (Torr and Zisserman): RANSAC scored by the truncated squared error,
// in the two forms the odometer offers. Sampling uses a seeded generator, so
// a run repeats exactly.
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "estimation/vo/planar_motion.hpp"
#include "hal/kit/random.hpp"

namespace estimation::vo {

// splitmix64 (the kit's): small, fast, and the same on every platform.
using SeededRng = hal::kit::Random;

struct MsacSettings {
  int max_iterations = 100;
  double confidence = 0.995;
  double threshold = 1.0;  // inlier distance, in the units of the points
  // Ground motion only: samples may also scale by up to this relative amount.
  double max_scale_change = 0.0;
};

struct MsacResult {
  int inliers = 0;
  int iterations = 0;
  double score = 0.0;      // sum of truncated squared errors of the best model
  bool found = false;
};

// Inter-frame homography x_prev ~ H x_cur on (undistorted, normalised) image
// points; threshold is a transfer distance in those units. `inlier` must
// have the points' size; it receives 1 for inliers.
MsacResult msac_homography(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
                           const MsacSettings& settings, SeededRng& rng,
                           std::span<std::uint8_t> inlier, Eigen::Matrix3d* H_out = nullptr);

// Floor motion prev = R(dyaw) cur + t from 2-point samples, on floor points (m).
MsacResult msac_ground_motion(std::span<const Eigen::Vector2d> prev,
                              std::span<const Eigen::Vector2d> cur, const MsacSettings& settings,
                              SeededRng& rng, std::span<std::uint8_t> inlier,
                              PlanarMotion* motion_out = nullptr);

// 4-point homography x_prev ~ H x_cur (H(2,2) = 1); false when degenerate.
bool homography_from_4(const Eigen::Vector2d* prev, const Eigen::Vector2d* cur, Eigen::Matrix3d& H);

// Scale s about `centre` and rigid motion m with prev = R (centre + s (cur - centre)) + t
// fitted in closed form (Umeyama in the plane); s is clamped to 1 +- max_change.
double fit_scale_about(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
                       const Eigen::Vector2d& centre, double max_change);

// Exact rigid motion from two matches; false when the two points coincide.
bool rigid_from_2(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& c0,
                  const Eigen::Vector2d& c1, PlanarMotion& m);

}  // namespace estimation::vo
