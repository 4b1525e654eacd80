#include "estimation/vo/msac.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/LU>

namespace estimation::vo {

namespace {

// Iterations needed to draw, with the given confidence, one all-inlier sample.
int needed_iterations(double inlier_fraction, int sample_size, double confidence, int cap) {
  if (inlier_fraction <= 0.0) return cap;
  const double p_good = std::pow(inlier_fraction, sample_size);
  if (p_good >= 1.0 - 1e-12) return 1;
  const double n = std::log(1.0 - confidence) / std::log(1.0 - p_good);
  if (!std::isfinite(n) || n > static_cast<double>(cap)) return cap;
  return std::max(1, static_cast<int>(std::ceil(n)));
}

void draw_distinct(SeededRng& rng, std::uint32_t n, int k, std::uint32_t* idx) {
  for (int i = 0; i < k; ++i) {
    bool fresh = false;
    while (!fresh) {
      idx[i] = rng.below(n);
      fresh = true;
      for (int j = 0; j < i; ++j) fresh = fresh && idx[j] != idx[i];
    }
  }
}

double transfer_error2(const Eigen::Matrix3d& H, const Eigen::Vector2d& prev, const Eigen::Vector2d& cur) {
  const Eigen::Vector3d q = H * Eigen::Vector3d(cur.x(), cur.y(), 1.0);
  if (!(std::abs(q.z()) > 1e-12)) return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d d = q.head<2>() / q.z() - prev;
  return d.squaredNorm();
}

// The search both models share (MSAC: Torr and Zisserman's truncated score):
// draw K distinct matches, fit a model to them (fit returns false for a
// degenerate sample), score every match's squared error truncated at the
// threshold (stopping as soon as the sum is no better than the best), keep
// the best model, and cut the iterations to what its inlier fraction needs at
// the asked confidence. On success `inlier` marks the best model's inliers.
template <int K, class Model, class Fit, class Error2>
MsacResult msac_search(std::size_t n, const MsacSettings& settings, SeededRng& rng, const Fit& fit,
                       const Error2& error2, std::span<std::uint8_t> inlier, Model& best_model) {
  MsacResult res;
  const double t2 = settings.threshold * settings.threshold;
  double best = std::numeric_limits<double>::infinity();
  int best_inliers = 0;
  int needed = settings.max_iterations;
  int it = 0;
  for (; it < needed && it < settings.max_iterations; ++it) {
    std::uint32_t idx[K];
    draw_distinct(rng, static_cast<std::uint32_t>(n), K, idx);
    Model model = best_model;
    if (!fit(idx, model)) continue;
    double score = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < n && score < best; ++i) {
      const double e2 = error2(model, i);
      if (e2 < t2) {
        score += e2;
        ++count;
      } else {
        score += t2;
      }
    }
    if (score < best) {
      best = score;
      best_model = model;
      best_inliers = count;
      needed = needed_iterations(static_cast<double>(count) / static_cast<double>(n), K, settings.confidence,
                                 settings.max_iterations);
    }
  }
  res.iterations = it;
  if (!std::isfinite(best)) return res;
  for (std::size_t i = 0; i < n; ++i) inlier[i] = error2(best_model, i) < t2 ? 1 : 0;
  res.inliers = best_inliers;
  res.score = best;
  res.found = true;
  return res;
}

}  // namespace

bool homography_from_4(const Eigen::Vector2d* prev, const Eigen::Vector2d* cur, Eigen::Matrix3d& H) {
  // Reject samples with three nearly collinear points (in either image).
  auto collinear = [](const Eigen::Vector2d* p) {
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        for (int c = b + 1; c < 4; ++c) {
          const Eigen::Vector2d u = p[b] - p[a], v = p[c] - p[a];
          const double area = std::abs(u.x() * v.y() - u.y() * v.x());
          if (area < 1e-6 * (u.squaredNorm() + v.squaredNorm()) + 1e-14) return true;
        }
    return false;
  };
  if (collinear(prev) || collinear(cur)) return false;
  Eigen::Matrix<double, 8, 8> A;
  Eigen::Matrix<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const double x = cur[i].x(), y = cur[i].y(), u = prev[i].x(), v = prev[i].y();
    A.row(2 * i) << x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y;
    A.row(2 * i + 1) << 0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y;
    b(2 * i) = u;
    b(2 * i + 1) = v;
  }
  const Eigen::PartialPivLU<Eigen::Matrix<double, 8, 8>> lu(A);
  if (!(std::abs(lu.determinant()) > 1e-18)) return false;
  const Eigen::Matrix<double, 8, 1> h = lu.solve(b);
  if (!h.allFinite()) return false;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  return true;
}

double fit_scale_about(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
                       const Eigen::Vector2d& centre, double max_change) {
  const std::size_t n = std::min(prev.size(), cur.size());
  if (n < 3 || !(max_change > 0.0)) return 1.0;
  Eigen::Vector2d mp = Eigen::Vector2d::Zero(), mq = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mp += prev[i];
    mq += cur[i] - centre;
  }
  mp /= static_cast<double>(n);
  mq /= static_cast<double>(n);
  double dot = 0.0, cross = 0.0, qq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = prev[i] - mp, q = cur[i] - centre - mq;
    dot += q.dot(p);
    cross += q.x() * p.y() - q.y() * p.x();
    qq += q.squaredNorm();
  }
  if (!(qq > 0.0)) return 1.0;
  // Umeyama: the scale of the best similarity is |sum p . R q| / sum |q|^2.
  const double s = std::hypot(dot, cross) / qq;
  if (!std::isfinite(s)) return 1.0;
  return std::clamp(s, 1.0 - max_change, 1.0 + max_change);
}

bool rigid_from_2(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& c0,
                  const Eigen::Vector2d& c1, PlanarMotion& m) {
  const Eigen::Vector2d dp = p1 - p0, dc = c1 - c0;
  if (!(dc.squaredNorm() > 1e-12) || !(dp.squaredNorm() > 1e-12)) return false;
  const double yaw = std::atan2(dc.x() * dp.y() - dc.y() * dp.x(), dc.dot(dp));
  const double c = std::cos(yaw), s = std::sin(yaw);
  // Fit through the midpoint so that both matches share the error.
  const Eigen::Vector2d mp = 0.5 * (p0 + p1), mc = 0.5 * (c0 + c1);
  m.dyaw = yaw;
  m.tx = mp.x() - (c * mc.x() - s * mc.y());
  m.ty = mp.y() - (s * mc.x() + c * mc.y());
  return true;
}

MsacResult msac_homography(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
                           const MsacSettings& settings, SeededRng& rng,
                           std::span<std::uint8_t> inlier, Eigen::Matrix3d* H_out) {
  std::fill(inlier.begin(), inlier.end(), std::uint8_t{0});
  if (prev.size() < 4 || cur.size() != prev.size() || inlier.size() != prev.size()) return {};
  Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
  const auto fit = [&](const std::uint32_t* idx, Eigen::Matrix3d& H) {
    const Eigen::Vector2d sp[4] = {prev[idx[0]], prev[idx[1]], prev[idx[2]], prev[idx[3]]};
    const Eigen::Vector2d sc[4] = {cur[idx[0]], cur[idx[1]], cur[idx[2]], cur[idx[3]]};
    return homography_from_4(sp, sc, H);
  };
  const auto error2 = [&](const Eigen::Matrix3d& H, std::size_t i) { return transfer_error2(H, prev[i], cur[i]); };
  const MsacResult res = msac_search<4>(prev.size(), settings, rng, fit, error2, inlier, best);
  if (res.found && H_out) *H_out = best;
  return res;
}

MsacResult msac_ground_motion(std::span<const Eigen::Vector2d> prev,
                              std::span<const Eigen::Vector2d> cur, const MsacSettings& settings,
                              SeededRng& rng, std::span<std::uint8_t> inlier,
                              PlanarMotion* motion_out) {
  std::fill(inlier.begin(), inlier.end(), std::uint8_t{0});
  if (prev.size() < 2 || cur.size() != prev.size() || inlier.size() != prev.size()) return {};
  const double t2 = settings.threshold * settings.threshold;
  // A rigid motion from two matches, with the sample's optional scale about its midpoint.
  struct Sample {
    PlanarMotion m;
    double scale = 1.0;
    Eigen::Vector2d mid = Eigen::Vector2d::Zero();
    double c = 1.0, s = 0.0;  // cos and sin of m.dyaw
  };
  Sample best;
  const auto fit = [&](const std::uint32_t* idx, Sample& x) {
    // Two points closer than a few thresholds give a poorly defined rotation.
    const Eigen::Vector2d dc = cur[idx[1]] - cur[idx[0]];
    if (dc.squaredNorm() < 16.0 * t2) return false;
    if (!rigid_from_2(prev[idx[0]], prev[idx[1]], cur[idx[0]], cur[idx[1]], x.m)) return false;
    x.scale = 1.0;
    if (settings.max_scale_change > 0.0) {
      x.scale = (prev[idx[1]] - prev[idx[0]]).norm() / dc.norm();
      if (std::abs(x.scale - 1.0) > settings.max_scale_change) return false;
    }
    x.mid = 0.5 * (cur[idx[0]] + cur[idx[1]]);
    x.c = std::cos(x.m.dyaw);
    x.s = std::sin(x.m.dyaw);
    return true;
  };
  const auto error2 = [&](const Sample& x, std::size_t i) {
    const Eigen::Vector2d q = x.mid + x.scale * (cur[i] - x.mid);
    const double ex = prev[i].x() - (x.c * q.x() - x.s * q.y() + x.m.tx);
    const double ey = prev[i].y() - (x.s * q.x() + x.c * q.y() + x.m.ty);
    return ex * ex + ey * ey;
  };
  const MsacResult res = msac_search<2>(prev.size(), settings, rng, fit, error2, inlier, best);
  if (res.found && motion_out) *motion_out = best.m;
  return res;
}

}  // namespace estimation::vo
