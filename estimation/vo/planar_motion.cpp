#include "estimation/vo/planar_motion.hpp"

#include <cmath>
#include <cstddef>

#include <Eigen/Cholesky>

namespace estimation::vo {

bool solve_linear_ls(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
                     LinearMotion& out) {
  if (prev.size() != cur.size() || prev.size() < 2) return false;
  // Sums of equation 11: (a, b) the current point, (u, v) the previous one.
  double A = 0.0, B = 0.0, C = 0.0, D = 0.0, E = 0.0, F = 0.0, G = 0.0;
  for (std::size_t i = 0; i < prev.size(); ++i) {
    const double a = cur[i].x(), b = cur[i].y();
    const double u = prev[i].x(), v = prev[i].y();
    A += a;
    B += b;
    C += a * a + b * b;
    D += u;
    E += v;
    F += a * u + b * v;
    G += a * v - b * u;
  }
  const double n = static_cast<double>(prev.size());
  const double den = n * C - A * A - B * B;  // n^2 times the spread of the current points
  if (!(den > 1e-12 * n * n)) return false;
  out.c = (n * F - A * D - B * E) / den;
  out.s = (n * G - A * E + B * D) / den;
  out.tx = (D - A * out.c + B * out.s) / n;
  out.ty = (E - B * out.c - A * out.s) / n;
  return std::isfinite(out.tx) && std::isfinite(out.ty) && std::isfinite(out.c) &&
         std::isfinite(out.s);
}

Eigen::Vector2d motion_residual(const PlanarMotion& m, const Eigen::Vector2d& prev,
                                const Eigen::Vector2d& cur) {
  const double c = std::cos(m.dyaw), s = std::sin(m.dyaw);
  return {prev.x() - (c * cur.x() - s * cur.y() + m.tx),
          prev.y() - (s * cur.x() + c * cur.y() + m.ty)};
}

void motion_residuals(const PlanarMotion& m, std::span<const Eigen::Vector2d> prev,
                      std::span<const Eigen::Vector2d> cur, double* out) {
  const double c = std::cos(m.dyaw), s = std::sin(m.dyaw);
  for (std::size_t i = 0; i < prev.size(); ++i) {
    out[2 * i] = prev[i].x() - (c * cur[i].x() - s * cur[i].y() + m.tx);
    out[2 * i + 1] = prev[i].y() - (s * cur[i].x() + c * cur[i].y() + m.ty);
  }
}

double rms_residual(const PlanarMotion& m, std::span<const Eigen::Vector2d> prev,
                    std::span<const Eigen::Vector2d> cur) {
  if (prev.empty()) return 0.0;
  const double c = std::cos(m.dyaw), s = std::sin(m.dyaw);
  double sum = 0.0;
  for (std::size_t i = 0; i < prev.size(); ++i) {
    const double ex = prev[i].x() - (c * cur[i].x() - s * cur[i].y() + m.tx);
    const double ey = prev[i].y() - (s * cur[i].x() + c * cur[i].y() + m.ty);
    sum += ex * ex + ey * ey;
  }
  return std::sqrt(sum / static_cast<double>(prev.size()));
}

namespace {
double cost(const PlanarMotion& m, std::span<const Eigen::Vector2d> prev,
            std::span<const Eigen::Vector2d> cur) {
  const double r = rms_residual(m, prev, cur);
  return r * r * static_cast<double>(prev.size());
}
}  // namespace

int refine_lm(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
              const PlanarMotion& init, int max_iterations, double tolerance, PlanarMotion& out) {
  if (prev.size() != cur.size() || prev.size() < 2) return -1;
  PlanarMotion m = init;
  double current = cost(m, prev, cur);
  double lambda = 1e-6;
  int it = 0;
  for (; it < max_iterations; ++it) {
    const double c = std::cos(m.dyaw), s = std::sin(m.dyaw);
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < prev.size(); ++i) {
      const double a = cur[i].x(), b = cur[i].y();
      const double rx = prev[i].x() - (c * a - s * b + m.tx);
      const double ry = prev[i].y() - (s * a + c * b + m.ty);
      // d r / d (tx, ty, dyaw)
      const double jx_yaw = s * a + c * b;    // -d(c a - s b)/dyaw
      const double jy_yaw = -(c * a - s * b); // -d(s a + c b)/dyaw
      Eigen::Matrix<double, 2, 3> J;
      J << -1.0, 0.0, jx_yaw, 0.0, -1.0, jy_yaw;
      JtJ.noalias() += J.transpose() * J;
      Jtr.noalias() += J.transpose() * Eigen::Vector2d(rx, ry);
    }
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix3d Aug = JtJ;
      Aug.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const Eigen::Vector3d delta = Aug.ldlt().solve(-Jtr);
      if (!delta.allFinite()) return -1;
      PlanarMotion trial{m.tx + delta(0), m.ty + delta(1), m.dyaw + delta(2)};
      const double trial_cost = cost(trial, prev, cur);
      if (trial_cost <= current) {
        const double gain = current - trial_cost;
        m = trial;
        current = trial_cost;
        lambda = std::max(lambda * 0.1, 1e-12);
        improved = true;
        if (delta.squaredNorm() < tolerance * tolerance || gain <= tolerance * tolerance) {
          out = m;
          return it + 1;
        }
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;  // at the minimum to machine precision
  }
  out = m;
  return it;
}

bool solve_linear_lm(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
                     int max_iterations, double tolerance, PlanarMotion& out) {
  LinearMotion lin;
  if (!solve_linear_ls(prev, cur, lin)) return false;
  const PlanarMotion init{lin.tx, lin.ty, std::atan2(lin.s, lin.c)};
  return refine_lm(prev, cur, init, max_iterations, tolerance, out) >= 0;
}

bool solve_rigid_closed_form(std::span<const Eigen::Vector2d> prev,
                             std::span<const Eigen::Vector2d> cur, PlanarMotion& out) {
  if (prev.size() != cur.size() || prev.size() < 2) return false;
  Eigen::Vector2d mp = Eigen::Vector2d::Zero(), mc = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < prev.size(); ++i) {
    mp += prev[i];
    mc += cur[i];
  }
  const double n = static_cast<double>(prev.size());
  mp /= n;
  mc /= n;
  double dot = 0.0, cross = 0.0, spread = 0.0;
  for (std::size_t i = 0; i < prev.size(); ++i) {
    const Eigen::Vector2d p = prev[i] - mp, q = cur[i] - mc;
    dot += q.x() * p.x() + q.y() * p.y();
    cross += q.x() * p.y() - q.y() * p.x();
    spread += q.squaredNorm();
  }
  if (!(spread > 1e-12 * n)) return false;
  // The rotation maximising sum p . R q; R q = (c qx - s qy, s qx + c qy).
  const double yaw = std::atan2(cross, dot);
  const double c = std::cos(yaw), s = std::sin(yaw);
  out.dyaw = yaw;
  out.tx = mp.x() - (c * mc.x() - s * mc.y());
  out.ty = mp.y() - (s * mc.x() + c * mc.y());
  return std::isfinite(out.tx) && std::isfinite(out.ty);
}

}  // namespace estimation::vo
