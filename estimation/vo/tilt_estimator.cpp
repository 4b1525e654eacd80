#include "estimation/vo/tilt_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/LU>

#include "estimation/vo/floor_geometry.hpp"
#include "estimation/vo/msac.hpp"
#include "estimation/vo/planar_motion.hpp"

namespace estimation::vo {

TiltEstimator::TiltEstimator(const Settings& s) : s_(s) { reset(); }

void TiltEstimator::reset() {
  delta_.setZero();
  P_ = Eigen::Matrix2d::Identity() * (s_.prior_sigma * s_.prior_sigma);
}

namespace {
constexpr std::size_t kMaxPoints = 256;

// Residuals of the best rigid fit for the tilt correction d; false on failure.
bool residuals(const Eigen::Isometry3d& T_BS, const TiltFrame& prev, const TiltFrame& cur,
               std::span<const Eigen::Vector2d> xp, std::span<const Eigen::Vector2d> xc,
               const Eigen::Vector2d& d, Eigen::Vector2d* fp, Eigen::Vector2d* fc, double* r,
               PlanarMotion* motion, double max_scale) {
  const FloorProjector pp(T_BS, prev.roll + d.x(), prev.pitch + d.y(), prev.height);
  const FloorProjector pc(T_BS, cur.roll + d.x(), cur.pitch + d.y(), cur.height);
  for (std::size_t i = 0; i < xp.size(); ++i) {
    if (!pp.back_project(xp[i], fp[i]) || !pc.back_project(xc[i], fc[i])) return false;
  }
  const std::span<const Eigen::Vector2d> sp(fp, xp.size()), sc(fc, xc.size());
  // The odometer's motion model: a small scale about the new camera's nadir
  // (height noise) before the rigid fit; left in, the height noise would be
  // read as tilt.
  if (max_scale > 0.0) {
    const Eigen::Vector2d nadir = pc.camera_in_L().head<2>();
    const double k = fit_scale_about(sp, sc, nadir, max_scale);
    for (std::size_t i = 0; i < xc.size(); ++i) fc[i] = nadir + k * (fc[i] - nadir);
  }
  PlanarMotion m;
  if (!solve_rigid_closed_form(sp, sc, m)) return false;
  for (std::size_t i = 0; i < xp.size(); ++i) {
    const Eigen::Vector2d e = motion_residual(m, fp[i], fc[i]);
    r[2 * i] = e.x();
    r[2 * i + 1] = e.y();
  }
  if (motion) *motion = m;
  return true;
}
}  // namespace

bool TiltEstimator::observe(const Eigen::Isometry3d& T_BS, const TiltFrame& prev,
                            const TiltFrame& cur, std::span<const Eigen::Vector2d> xn_prev,
                            std::span<const Eigen::Vector2d> xn_cur, double dt) {
  if (dt > 0.0) P_ += Eigen::Matrix2d::Identity() * (s_.walk_sigma * s_.walk_sigma * dt);
  const std::size_t n = std::min<std::size_t>(std::min(xn_prev.size(), xn_cur.size()), kMaxPoints);
  if (n < 6) return false;
  const auto xp = xn_prev.first(n), xc = xn_cur.first(n);
  // Fixed-size scratch on the stack: no allocation per frame.
  Eigen::Vector2d fp[kMaxPoints], fc[kMaxPoints];
  double r0[2 * kMaxPoints], r1[2 * kMaxPoints], r2[2 * kMaxPoints];
  PlanarMotion m0;
  if (!residuals(T_BS, prev, cur, xp, xc, delta_, fp, fc, r0, &m0, s_.max_scale_change)) return false;
  if (std::hypot(m0.tx, m0.ty) < s_.min_translation) return false;
  const double h = 1e-4;
  if (!residuals(T_BS, prev, cur, xp, xc, delta_ + Eigen::Vector2d(h, 0.0), fp, fc, r1, nullptr, s_.max_scale_change) ||
      !residuals(T_BS, prev, cur, xp, xc, delta_ + Eigen::Vector2d(0.0, h), fp, fc, r2, nullptr, s_.max_scale_change))
    return false;
  Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
  Eigen::Vector2d Jtr = Eigen::Vector2d::Zero();
  double rr = 0.0;
  for (std::size_t k = 0; k < 2 * n; ++k) {
    const Eigen::Vector2d j((r1[k] - r0[k]) / h, (r2[k] - r0[k]) / h);
    JtJ.noalias() += j * j.transpose();
    Jtr += j * r0[k];
    rr += r0[k] * r0[k];
  }
  // Residual variance per coordinate: 2n residuals, 3 motion (+ scale) + 2 tilt parameters.
  const double dof = static_cast<double>(2 * n) - (s_.max_scale_change > 0.0 ? 6.0 : 5.0);
  const double sigma2 = std::max(rr / dof, 1e-12);
  const Eigen::Matrix2d info = JtJ / (sigma2 * s_.step_variance_inflation);
  const Eigen::Vector2d step = -JtJ.fullPivLu().solve(Jtr);
  if (!step.allFinite()) return false;
  // Information-form fusion of the prior (delta_, P_) with the step's estimate.
  const Eigen::Matrix2d P_new = (P_.inverse() + info).inverse();
  const Eigen::Vector2d d_new = delta_ + P_new * (info * step);
  if (!d_new.allFinite()) return false;
  delta_ = d_new.cwiseMax(-s_.max_correction).cwiseMin(s_.max_correction);
  P_ = P_new;
  return true;
}

}  // namespace estimation::vo
