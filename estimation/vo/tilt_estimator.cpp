#include "estimation/vo/tilt_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "estimation/vo/floor_geometry.hpp"
#include "estimation/vo/msac.hpp"
#include "estimation/vo/planar_motion.hpp"

namespace estimation::vo {

namespace {
constexpr std::size_t kMaxPoints = 256;
constexpr double kStep = 1e-4;  // rad, finite-difference step

// Back-projects xs through the frame with the correction d added to its roll
// and pitch; also returns the camera's nadir. False when a ray misses the floor.
bool back_project_all(const Eigen::Isometry3d& T_BS, const TiltFrame& f, const Eigen::Vector2d& d,
                      std::span<const Eigen::Vector2d> xs, Eigen::Vector2d* out, Eigen::Vector2d* nadir) {
  const FloorProjector proj(T_BS, f.roll + d.x(), f.pitch + d.y(), f.height);
  for (std::size_t i = 0; i < xs.size(); ++i)
    if (!proj.back_project(xs[i], out[i])) return false;
  if (nadir) *nadir = proj.camera_in_L().head<2>();
  return true;
}

// Residuals (2 per point) of the best rigid fit of fc onto fp, after the
// odometer's motion model takes out a small scale about the new camera's nadir
// (height noise; left in, it would be read as tilt). False on failure.
bool rigid_residuals(const Eigen::Vector2d* fp, const Eigen::Vector2d* fc, std::size_t n,
                     const Eigen::Vector2d& nadir, double max_scale, Eigen::Vector2d* work,
                     double* r, PlanarMotion* motion) {
  const std::span<const Eigen::Vector2d> sp(fp, n), sc(fc, n);
  if (max_scale > 0.0) {
    const double k = fit_scale_about(sp, sc, nadir, max_scale);
    for (std::size_t i = 0; i < n; ++i) work[i] = nadir + k * (fc[i] - nadir);
  } else {
    std::copy(fc, fc + n, work);
  }
  const std::span<const Eigen::Vector2d> sw(work, n);
  PlanarMotion m;
  if (!solve_rigid_closed_form(sp, sw, m)) return false;
  motion_residuals(m, sp, sw, r);
  if (motion) *motion = m;
  return true;
}

double residual_sum_of_squares(const double* r, std::size_t n) {
  double rr = 0.0;
  for (std::size_t k = 0; k < 2 * n; ++k) rr += r[k] * r[k];
  return rr;
}

// Noise variance per coordinate from a sum of squares of 2n residuals against
// the motion (3), the scale (1 when fitted) and the tilt parameters.
double noise_variance(double rr, std::size_t n, bool scale, int tilt_params) {
  const double dof = static_cast<double>(2 * n) - (scale ? 4.0 : 3.0) - tilt_params;
  return std::max(rr / dof, 1e-12);
}
}  // namespace

TiltEstimator::TiltEstimator(const Settings& s) : s_(s) {
  for (auto* v : {&fp0_, &fc0_, &fp1_, &fc1_, &work_}) v->resize(kMaxPoints);
  for (auto& r : r_) r.resize(2 * kMaxPoints);
  reset();
}

void TiltEstimator::reset() {
  delta_.setZero();
  pair_prev_.setZero();
  held_ = false;
  P_ = Eigen::Matrix2d::Identity() * (s_.prior_sigma * s_.prior_sigma);
}

bool TiltEstimator::observe(const Eigen::Isometry3d& T_BS, const TiltFrame& prev,
                            const TiltFrame& cur, std::span<const Eigen::Vector2d> xn_prev,
                            std::span<const Eigen::Vector2d> xn_cur, double dt) {
  const std::size_t n = std::min<std::size_t>(std::min(xn_prev.size(), xn_cur.size()), kMaxPoints);
  pair_prev_ = delta_;
  held_ = false;
  if (n < 6) {
    if (dt > 0.0) P_ += Eigen::Matrix2d::Identity() * (s_.walk_sigma * s_.walk_sigma * dt);
    return false;
  }
  const auto xp = xn_prev.first(n), xc = xn_cur.first(n);
  return s_.per_frame ? observe_per_frame(T_BS, prev, cur, xp, xc, dt) : observe_shared(T_BS, prev, cur, xp, xc, dt);
}

bool TiltEstimator::observe_shared(const Eigen::Isometry3d& T_BS, const TiltFrame& prev,
                                   const TiltFrame& cur, std::span<const Eigen::Vector2d> xp,
                                   std::span<const Eigen::Vector2d> xc, double dt) {
  const std::size_t n = xp.size();
  if (dt > 0.0) P_ += Eigen::Matrix2d::Identity() * (s_.walk_sigma * s_.walk_sigma * dt);
  const double ms = s_.max_scale_change;
  // Residuals with both frames corrected by d.
  auto eval = [&](const Eigen::Vector2d& d, double* r, PlanarMotion* m) {
    Eigen::Vector2d nadir;
    return back_project_all(T_BS, prev, d, xp, fp0_.data(), nullptr) &&
           back_project_all(T_BS, cur, d, xc, fc0_.data(), &nadir) &&
           rigid_residuals(fp0_.data(), fc0_.data(), n, nadir, ms, work_.data(), r, m);
  };
  PlanarMotion m0;
  double* r0 = r_[0].data();
  double* r1 = r_[1].data();
  double* r2 = r_[2].data();
  if (!eval(delta_, r0, &m0)) return false;
  if (std::hypot(m0.tx, m0.ty) < s_.min_translation) return false;
  if (!eval(delta_ + Eigen::Vector2d(kStep, 0.0), r1, nullptr) ||
      !eval(delta_ + Eigen::Vector2d(0.0, kStep), r2, nullptr))
    return false;
  Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
  Eigen::Vector2d Jtr = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < 2 * n; ++k) {
    const Eigen::Vector2d j((r1[k] - r0[k]) / kStep, (r2[k] - r0[k]) / kStep);
    JtJ.noalias() += j * j.transpose();
    Jtr += j * r0[k];
  }
  const double sigma2 = noise_variance(residual_sum_of_squares(r0, n), n, ms > 0.0, 2);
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

bool TiltEstimator::observe_per_frame(const Eigen::Isometry3d& T_BS, const TiltFrame& prev,
                                      const TiltFrame& cur, std::span<const Eigen::Vector2d> xp,
                                      std::span<const Eigen::Vector2d> xc, double dt) {
  const std::size_t n = xp.size();
  using Mat4 = Eigen::Matrix4d;
  using Vec4 = Eigen::Vector4d;
  const Eigen::Matrix2d Q = Eigen::Matrix2d::Identity() * (s_.walk_sigma * s_.walk_sigma * std::max(dt, 0.0));
  const double ms = s_.max_scale_change;
  // No information from this pair: the correction carries over, its variance grown by the walk.
  auto no_information = [&] {
    P_ += Q;
    return false;
  };
  // In the basis of the common error c = (a + b) / 2 and the change r = b - a
  // of the offsets (a, b) to the anchor's correction (the anchor gets
  // delta_ + a, the new frame delta_ + b; a = c - r/2, b = c + r/2). The
  // images hold the two with very different strength, and their steps are
  // correlated from pair to pair differently: each gets its own inflation.
  Mat4 M;
  M << Eigen::Matrix2d::Identity(), -0.5 * Eigen::Matrix2d::Identity(),
      Eigen::Matrix2d::Identity(), 0.5 * Eigen::Matrix2d::Identity();
  double* r[5] = {r_[0].data(), r_[1].data(), r_[2].data(), r_[3].data(), r_[4].data()};
  const Eigen::Vector2d e[2] = {Eigen::Vector2d(kStep, 0.0), Eigen::Vector2d(0.0, kStep)};

  // Gauss-Newton on the pair's residual alone; the prior comes in after. The
  // change between frames can be a few tenths of a degree, where one step
  // leaves a bias of a few percent, always of the same sign: when the first
  // step moves the change by more than kIterateAbove, it is taken on the
  // change alone and a second, full step follows.
  constexpr int kMaxIterations = 2;
  constexpr double kIterateAbove = 2e-4;  // rad
  Vec4 x = Vec4::Zero();  // (c, r)
  Mat4 H = Mat4::Zero();
  Vec4 g = Vec4::Zero(), step = Vec4::Zero();
  double rr = 0.0;
  double translation = 0.0;
  for (int it = 0; it < kMaxIterations; ++it) {
    const Vec4 ab = M * x;
    const Eigen::Vector2d da = delta_ + ab.head<2>(), db = delta_ + ab.tail<2>();
    // Each column of the Jacobian moves one frame only: only that frame is
    // back-projected again.
    Eigen::Vector2d nadir0, nadir1;
    PlanarMotion m0;
    bool ok = back_project_all(T_BS, prev, da, xp, fp0_.data(), nullptr) &&
              back_project_all(T_BS, cur, db, xc, fc0_.data(), &nadir0) &&
              rigid_residuals(fp0_.data(), fc0_.data(), n, nadir0, ms, work_.data(), r[0], &m0);
    for (int c = 0; ok && c < 2; ++c) {
      ok = back_project_all(T_BS, prev, da + e[c], xp, fp1_.data(), nullptr) &&
           rigid_residuals(fp1_.data(), fc0_.data(), n, nadir0, ms, work_.data(), r[1 + c], nullptr);
    }
    for (int c = 0; ok && c < 2; ++c) {
      ok = back_project_all(T_BS, cur, db + e[c], xc, fc1_.data(), &nadir1) &&
           rigid_residuals(fp0_.data(), fc1_.data(), n, nadir1, ms, work_.data(), r[3 + c], nullptr);
    }
    if (!ok) {
      if (it > 0) break;  // keep the first step
      return no_information();
    }
    translation = std::hypot(m0.tx, m0.ty);
    Mat4 JtJ = Mat4::Zero();
    Vec4 Jtr = Vec4::Zero();
    for (std::size_t k = 0; k < 2 * n; ++k) {
      const Vec4 j((r[1][k] - r[0][k]) / kStep, (r[2][k] - r[0][k]) / kStep,
                   (r[3][k] - r[0][k]) / kStep, (r[4][k] - r[0][k]) / kStep);
      JtJ.noalias() += j * j.transpose();
      Jtr += j * r[0][k];
    }
    H = M.transpose() * JtJ * M;
    g = M.transpose() * Jtr;
    rr = residual_sum_of_squares(r[0], n);
    // Lightly regularised: a direction the pair does not observe gets a
    // bounded step and, below, no information.
    const double eps = 1e-9 * std::max(H.trace(), 1e-30);
    step = -(H + eps * Mat4::Identity()).ldlt().solve(g);
    if (!step.allFinite()) {
      if (it > 0) break;
      return no_information();
    }
    if (it + 1 < kMaxIterations && step.tail<2>().cwiseAbs().maxCoeff() >= kIterateAbove) {
      // A large change: step on the change alone and linearise again. Until
      // the change is out, the frames look shifted against each other (by
      // height times the change), a false baseline from which the common
      // error would seem observed.
      step.head<2>().setZero();
      step.tail<2>() = -(H.bottomRightCorner<2, 2>() + eps * Eigen::Matrix2d::Identity()).ldlt().solve(g.tail<2>());
      if (!step.allFinite()) return no_information();
      x += step;
      continue;
    }
    x += step;
    break;
  }
  // The noise is what the last step leaves: |r0 + J step|^2 = |r0|^2 + 2 step.g + step' H step.
  const double rr_after = rr + 2.0 * step.dot(g) + step.dot(H * step);
  // The information is the pair's geometry (the Jacobian, H) over the match
  // noise, the noise being the fit's but never less than what a tracker
  // achieves (min_match_sigma, on the floor: times the height): exact-looking
  // matches do not make a weak geometry strong.
  const double floor_m = s_.min_match_sigma * 0.5 * (prev.height + cur.height);
  const double sigma2 = std::max(noise_variance(std::max(rr_after, 0.0), n, ms > 0.0, 4), floor_m * floor_m);
  Vec4 w;
  w << Eigen::Vector2d::Constant(1.0 / std::sqrt(s_.step_variance_inflation)),
      Eigen::Vector2d::Constant(1.0 / std::sqrt(s_.relative_step_variance_inflation));
  Mat4 info = w.asDiagonal() * (H / sigma2) * w.asDiagonal();
  held_ = translation < s_.min_translation;
  if (held_) return observe_held(info, x, Q);
  const Vec4 eta = info * x;  // the measurement: x, with information `info`

  // Prior over (c, r): the anchor's correction ~ N(0, P) (offset), the change
  // the fed error's walk over dt ~ N(0, Q); c = a + r/2.
  Mat4 prior = Mat4::Zero();
  prior.topLeftCorner<2, 2>() = P_ + 0.25 * Q;
  prior.topRightCorner<2, 2>() = 0.5 * Q;
  prior.bottomLeftCorner<2, 2>() = 0.5 * Q;
  prior.bottomRightCorner<2, 2>() = Q;
  // No time between the frames: the change is zero; keep a tiny walk so the prior inverts.
  if (!(Q(0, 0) > 0.0)) prior.bottomRightCorner<2, 2>() += Eigen::Matrix2d::Identity() * 1e-12;
  const Mat4 post_cov = (prior.inverse() + info).inverse();
  const Vec4 mean = post_cov * eta;
  if (!mean.allFinite() || !post_cov.allFinite()) return no_information();
  // The anchor's correction, revised (a = c - r/2), and the new frame's (b = c + r/2).
  Eigen::Matrix<double, 2, 4> L;
  L << Eigen::Matrix2d::Identity(), 0.5 * Eigen::Matrix2d::Identity();
  const Eigen::Vector2d a = mean.head<2>() - 0.5 * mean.tail<2>();
  pair_prev_ = (delta_ + a).cwiseMax(-s_.max_correction).cwiseMin(s_.max_correction);
  delta_ = (delta_ + L * mean).cwiseMax(-s_.max_correction).cwiseMin(s_.max_correction);
  P_ = L * post_cov * L.transpose();
  return true;
}

bool TiltEstimator::observe_held(const Eigen::Matrix4d& info_cr, const Eigen::Vector4d& x_cr,
                                 const Eigen::Matrix2d& Q) {
  // Without translation (a turn on the spot, a hover) the floor's normal is
  // not observable from the two images. The anchor's correction (offset a)
  // is then held: a Schmidt ("consider") update, in which a gets no gain from
  // this pair, and the change r = b - a gets the gain that is best given
  // that a is not revised, its own error (variance P) counted. The pair's
  // measurement is its Gauss-Newton solution x over (a, r), with the
  // information of its geometry, so a rotation about the true vertical, which
  // mixes the common error into the change, lowers the change's precision as
  // it should. Before, the change was taken from the joint solve with the
  // information it would have with the common error known: in a turn it
  // claimed several times its precision (NEES 6-500) and moved the
  // correction, and the position, by up to 0.4 degrees (1 m: 7 mm) a frame on
  // a poor floor.
  using Mat2 = Eigen::Matrix2d;
  using Mat4 = Eigen::Matrix4d;
  const Mat2 I2 = Mat2::Identity();
  Mat4 T;  // (a, r) -> (c, r): c = a + r/2
  T << I2, 0.5 * I2, Mat2::Zero(), I2;
  const Mat4 info = T.transpose() * info_cr * T;
  Eigen::Vector4d z;
  z << x_cr.head<2>() - 0.5 * x_cr.tail<2>(), x_cr.tail<2>();
  // Prior over (a, r): independent, P and the walk Q.
  Mat4 prior = Mat4::Zero();
  prior.topLeftCorner<2, 2>() = P_;
  prior.bottomRightCorner<2, 2>() = Q(0, 0) > 0.0 ? Q : Mat2(I2 * 1e-12);
  // S = prior + info^-1, S^-1 = W info with W = (I + info prior)^-1: no
  // inverse of the (possibly singular) information is needed.
  const Mat4 W = (Mat4::Identity() + info * prior).inverse();
  const Mat4 S_inv = W * info;
  Eigen::Matrix<double, 2, 4> cov_rz = Eigen::Matrix<double, 2, 4>::Zero();
  cov_rz.rightCols<2>() = prior.bottomRightCorner<2, 2>();
  const Eigen::Matrix<double, 2, 4> Kr = cov_rz * S_inv;
  const Eigen::Vector2d r = Kr * z;
  // Errors: e_r = (sel_r - Kr) e0 - Kr v, e_a unchanged; cov(Kr v) = Kr info^-1 Kr'
  // = cov_rz W info W' cov_rz'.
  Eigen::Matrix<double, 2, 4> A = -Kr;
  A.rightCols<2>() += I2;
  const Eigen::Matrix<double, 2, 4> Ap = A * prior;
  const Mat2 Prr = Ap * A.transpose() + cov_rz * W * info * W.transpose() * cov_rz.transpose();
  const Mat2 Pra = Ap.leftCols<2>();
  // The new frame's correction b = a + r.
  const Mat2 Pbb = P_ + Prr + Pra + Pra.transpose();
  if (!r.allFinite() || !Pbb.allFinite()) {
    P_ += Q;
    return false;
  }
  pair_prev_ = delta_;
  delta_ = (delta_ + r).cwiseMax(-s_.max_correction).cwiseMin(s_.max_correction);
  P_ = 0.5 * (Pbb + Pbb.transpose());
  return true;
}

}  // namespace estimation::vo
