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
  MsacResult res;
  const std::size_t n = prev.size();
  std::fill(inlier.begin(), inlier.end(), std::uint8_t{0});
  if (n < 4 || cur.size() != n || inlier.size() != n) return res;
  const double t2 = settings.threshold * settings.threshold;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Matrix3d best_H = Eigen::Matrix3d::Identity();
  int best_inliers = 0;
  int needed = settings.max_iterations;
  int it = 0;
  for (; it < needed && it < settings.max_iterations; ++it) {
    std::uint32_t idx[4];
    draw_distinct(rng, static_cast<std::uint32_t>(n), 4, idx);
    const Eigen::Vector2d sp[4] = {prev[idx[0]], prev[idx[1]], prev[idx[2]], prev[idx[3]]};
    const Eigen::Vector2d sc[4] = {cur[idx[0]], cur[idx[1]], cur[idx[2]], cur[idx[3]]};
    Eigen::Matrix3d H;
    if (!homography_from_4(sp, sc, H)) continue;
    double score = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < n && score < best; ++i) {
      const double e2 = transfer_error2(H, prev[i], cur[i]);
      if (e2 < t2) {
        score += e2;
        ++count;
      } else {
        score += t2;
      }
    }
    if (score < best) {
      best = score;
      best_H = H;
      best_inliers = count;
      needed = needed_iterations(static_cast<double>(count) / static_cast<double>(n), 4,
                                 settings.confidence, settings.max_iterations);
    }
  }
  res.iterations = it;
  if (!std::isfinite(best)) return res;
  for (std::size_t i = 0; i < n; ++i)
    inlier[i] = transfer_error2(best_H, prev[i], cur[i]) < t2 ? 1 : 0;
  res.inliers = best_inliers;
  res.score = best;
  res.found = true;
  if (H_out) *H_out = best_H;
  return res;
}

MsacResult msac_ground_motion(std::span<const Eigen::Vector2d> prev,
                              std::span<const Eigen::Vector2d> cur, const MsacSettings& settings,
                              SeededRng& rng, std::span<std::uint8_t> inlier,
                              PlanarMotion* motion_out) {
  MsacResult res;
  const std::size_t n = prev.size();
  std::fill(inlier.begin(), inlier.end(), std::uint8_t{0});
  if (n < 2 || cur.size() != n || inlier.size() != n) return res;
  const double t2 = settings.threshold * settings.threshold;
  double best = std::numeric_limits<double>::infinity();
  PlanarMotion best_m;
  double best_scale = 1.0;
  Eigen::Vector2d best_mid = Eigen::Vector2d::Zero();
  int best_inliers = 0;
  int needed = settings.max_iterations;
  int it = 0;
  for (; it < needed && it < settings.max_iterations; ++it) {
    std::uint32_t idx[2];
    draw_distinct(rng, static_cast<std::uint32_t>(n), 2, idx);
    PlanarMotion m;
    // Two points closer than a few thresholds give a poorly defined rotation.
    const Eigen::Vector2d dc = cur[idx[1]] - cur[idx[0]];
    if (dc.squaredNorm() < 16.0 * t2) continue;
    if (!rigid_from_2(prev[idx[0]], prev[idx[1]], cur[idx[0]], cur[idx[1]], m)) continue;
    // Optional scale of the sample, about its midpoint.
    double scale = 1.0;
    if (settings.max_scale_change > 0.0) {
      scale = (prev[idx[1]] - prev[idx[0]]).norm() / dc.norm();
      if (std::abs(scale - 1.0) > settings.max_scale_change) continue;
    }
    const Eigen::Vector2d mid = 0.5 * (cur[idx[0]] + cur[idx[1]]);
    const double c = std::cos(m.dyaw), s = std::sin(m.dyaw);
    double score = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < n && score < best; ++i) {
      const Eigen::Vector2d q = mid + scale * (cur[i] - mid);
      const double ex = prev[i].x() - (c * q.x() - s * q.y() + m.tx);
      const double ey = prev[i].y() - (s * q.x() + c * q.y() + m.ty);
      const double e2 = ex * ex + ey * ey;
      if (e2 < t2) {
        score += e2;
        ++count;
      } else {
        score += t2;
      }
    }
    if (score < best) {
      best = score;
      best_m = m;
      best_scale = scale;
      best_mid = mid;
      best_inliers = count;
      needed = needed_iterations(static_cast<double>(count) / static_cast<double>(n), 2,
                                 settings.confidence, settings.max_iterations);
    }
  }
  res.iterations = it;
  if (!std::isfinite(best)) return res;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d q = best_mid + best_scale * (cur[i] - best_mid);
    inlier[i] = motion_residual(best_m, prev[i], q).squaredNorm() < t2 ? 1 : 0;
  }
  res.inliers = best_inliers;
  res.score = best;
  res.found = true;
  if (motion_out) *motion_out = best_m;
  return res;
}

}  // namespace estimation::vo
