#include "estimation/evaluation/metrics.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "hal/kit/angles.hpp"

namespace estimation::evaluation {

std::vector<std::pair<std::size_t, std::size_t>> associate(const Trajectory& a, const Trajectory& b, TimeNs max_dt) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t j = 0;
  for (std::size_t i = 0; i < a.size() && !b.empty(); ++i) {
    while (j + 1 < b.size() && std::llabs(b[j + 1].t - a[i].t) <= std::llabs(b[j].t - a[i].t)) ++j;
    if (std::llabs(b[j].t - a[i].t) <= max_dt && (out.empty() || out.back().second != j)) out.emplace_back(i, j);
  }
  return out;
}


PaperErrors paper_errors(const Trajectory& e, const Trajectory& g) {
  PaperErrors r;
  r.n = std::min(e.size(), g.size());
  if (r.n == 0) return r;
  for (std::size_t i = 0; i < r.n; ++i) {
    r.x_cm += std::abs(e[i].p.x() - g[i].p.x());
    r.y_cm += std::abs(e[i].p.y() - g[i].p.y());
    r.yaw_deg += std::abs(hal::kit::angle_difference(yaw_of(e[i].q), yaw_of(g[i].q)));
  }
  const double n = static_cast<double>(r.n);
  r.x_cm *= 100.0 / n;
  r.y_cm *= 100.0 / n;
  r.yaw_deg *= 180.0 / std::numbers::pi / n;
  return r;
}

const char* to_string(Alignment a) {
  switch (a) {
    case Alignment::none: return "none (xy)";
    case Alignment::se2: return "SE(2) (xy)";
    case Alignment::se3: return "SE(3) (xyz)";
  }
  return "?";
}

double ate_rmse(const Trajectory& e, const Trajectory& g, Alignment alignment) {
  const std::size_t n = std::min(e.size(), g.size());
  if (n == 0) return 0.0;
  std::vector<Eigen::Vector3d> pe(n), pg(n);
  for (std::size_t i = 0; i < n; ++i) {
    pe[i] = e[i].p;
    pg[i] = g[i].p;
    if (alignment != Alignment::se3) pe[i].z() = pg[i].z() = 0.0;
  }
  if (alignment != Alignment::none) {
    Eigen::Vector3d ce = Eigen::Vector3d::Zero(), cg = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      ce += pe[i];
      cg += pg[i];
    }
    ce /= static_cast<double>(n);
    cg /= static_cast<double>(n);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    if (alignment == Alignment::se2) {
      double s = 0.0, c = 0.0;  // best rotation angle of the centred estimate onto the truth
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d a = pe[i] - ce, b = pg[i] - cg;
        c += a.x() * b.x() + a.y() * b.y();
        s += a.x() * b.y() - a.y() * b.x();
      }
      R = Eigen::AngleAxisd(std::atan2(s, c), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    } else {
      Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  // Kabsch: R maximises sum b^T R a
      for (std::size_t i = 0; i < n; ++i) H += (pe[i] - ce) * (pg[i] - cg).transpose();
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
      if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1.0;
      R = svd.matrixV() * D * svd.matrixU().transpose();
    }
    for (std::size_t i = 0; i < n; ++i) pe[i] = R * (pe[i] - ce) + cg;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += (pe[i] - pg[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(n));
}

double path_length_xy(const Trajectory& g) {
  double len = 0.0;
  for (std::size_t i = 1; i < g.size(); ++i) len += (g[i].p - g[i - 1].p).head<2>().norm();
  return len;
}

double drift_percent(const Trajectory& e, const Trajectory& g) {
  const std::size_t n = std::min(e.size(), g.size());
  if (n < 2) return 0.0;
  Trajectory gt(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(n));
  const double len = path_length_xy(gt);
  if (len <= 0.0) return 0.0;
  return 100.0 * (e[n - 1].p - g[n - 1].p).head<2>().norm() / len;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

Percentiles percentiles(const std::vector<double>& v) {
  Percentiles p;
  p.n = v.size();
  if (v.empty()) return p;
  p.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  p.p50 = percentile(v, 0.50);
  p.p90 = percentile(v, 0.90);
  p.p99 = percentile(v, 0.99);
  p.max = *std::max_element(v.begin(), v.end());
  return p;
}

}  // namespace estimation::evaluation
