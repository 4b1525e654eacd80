#include "estimation/laser/scan_matcher.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "hal/kit/angles.hpp"

namespace estimation::laser {

using hal::kit::wrap_angle;

Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return Pose2{a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrap_angle(a.yaw + b.yaw)};
}

Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return Pose2{-(c * a.x + s * a.y), -(-s * a.x + c * a.y), wrap_angle(-a.yaw)};
}

Pose2 between(const Pose2& a, const Pose2& b) { return compose(inverse(a), b); }

ScanMatcher::ScanMatcher(MatcherConfig config) : config_(config) {}

void ScanMatcher::set_reference(const LevelPoints& reference) {
  ref_count_ = reference.count;
  const auto n = static_cast<std::size_t>(ref_count_);
  std::copy_n(reference.p.begin(), n, ref_.begin());
  if (ref_count_ == 0) return;

  // Line normals from each point's neighbours along the scan (they are in
  // angular order): PCA of the points within normal_radius.
  const double r2 = config_.normal_radius * config_.normal_radius;
  for (int i = 0; i < ref_count_; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    int k = 0;
    for (int j = std::max(0, i - 3); j <= std::min(ref_count_ - 1, i + 3); ++j) {
      if ((ref_[static_cast<std::size_t>(j)] - ref_[ui]).squaredNorm() <= r2) {
        mean += ref_[static_cast<std::size_t>(j)];
        ++k;
      }
    }
    has_normal_[ui] = false;
    if (k < 3) continue;
    mean /= k;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int j = std::max(0, i - 3); j <= std::min(ref_count_ - 1, i + 3); ++j) {
      const Eigen::Vector2d d = ref_[static_cast<std::size_t>(j)] - mean;
      if ((ref_[static_cast<std::size_t>(j)] - ref_[ui]).squaredNorm() <= r2) cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const double lmax = eig.eigenvalues()(1);
    if (lmax <= 0 || eig.eigenvalues()(0) > config_.max_planarity * lmax) continue;
    normal_[ui] = eig.eigenvectors().col(0).normalized();
    has_normal_[ui] = true;
    // How far along the line its points reach: a match beyond that is a corner or an edge.
    double reach = 0;
    const Eigen::Vector2d tangent(-normal_[ui].y(), normal_[ui].x());
    for (int j = std::max(0, i - 3); j <= std::min(ref_count_ - 1, i + 3); ++j) {
      const Eigen::Vector2d d = ref_[static_cast<std::size_t>(j)] - ref_[ui];
      if (d.squaredNorm() <= r2) reach = std::max(reach, std::abs(tangent.dot(d)));
    }
    line_reach_[ui] = reach;
  }

  normal_count_ = static_cast<int>(std::count(has_normal_.begin(), has_normal_.begin() + ref_count_, true));

  // Nearest-neighbour grid over the reference's bounding box.
  Eigen::Vector2d lo = ref_[0], hi = ref_[0];
  for (std::size_t i = 1; i < n; ++i) {
    lo = lo.cwiseMin(ref_[i]);
    hi = hi.cwiseMax(ref_[i]);
  }
  const double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  cell_ = std::max(config_.grid_cell, extent / (kGridMax - 1));
  grid_origin_ = lo;
  grid_w_ = std::min(kGridMax, static_cast<int>((hi.x() - lo.x()) / cell_) + 1);
  grid_h_ = std::min(kGridMax, static_cast<int>((hi.y() - lo.y()) / cell_) + 1);
  const int cells = grid_w_ * grid_h_;
  std::fill_n(cell_start_.begin(), cells + 1, 0);
  auto cell_of = [&](const Eigen::Vector2d& p) {
    const int cx = std::clamp(static_cast<int>((p.x() - lo.x()) / cell_), 0, grid_w_ - 1);
    const int cy = std::clamp(static_cast<int>((p.y() - lo.y()) / cell_), 0, grid_h_ - 1);
    return cy * grid_w_ + cx;
  };
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[static_cast<std::size_t>(cell_of(ref_[i]) + 1)];
  for (int c = 0; c < cells; ++c) cell_start_[static_cast<std::size_t>(c + 1)] += cell_start_[static_cast<std::size_t>(c)];
  // Second pass: place indices; use the end of each cell as a moving cursor.
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<std::size_t>(cell_of(ref_[i]));
    sorted_[static_cast<std::size_t>(cell_start_[c])] = static_cast<std::int16_t>(i);
    ++cell_start_[c];
  }
  // Cursors now sit at each cell's end: shift back by one cell to restore starts.
  for (int c = cells; c > 0; --c) cell_start_[static_cast<std::size_t>(c)] = cell_start_[static_cast<std::size_t>(c - 1)];
  cell_start_[0] = 0;
}

ScanMatcher::Candidate ScanMatcher::correspondence(const Eigen::Vector2d& q, double radius,
                                                   bool allow_point) const {
  Candidate best;
  const int cx = static_cast<int>(std::floor((q.x() - grid_origin_.x()) / cell_));
  const int cy = static_cast<int>(std::floor((q.y() - grid_origin_.y()) / cell_));
  const int reach = static_cast<int>(std::ceil(radius / cell_));
  if (cx < -reach || cy < -reach || cx >= grid_w_ + reach || cy >= grid_h_ + reach) return best;
  const double r2 = radius * radius;
  double best_line = radius;  // smallest point-to-line distance so far
  double best_point2 = r2;    // smallest squared point distance (fallback)
  int best_point = -1;
  for (int y = std::max(0, cy - reach); y <= std::min(grid_h_ - 1, cy + reach); ++y) {
    for (int x = std::max(0, cx - reach); x <= std::min(grid_w_ - 1, cx + reach); ++x) {
      const auto c = static_cast<std::size_t>(y * grid_w_ + x);
      for (std::int32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
        const auto i = static_cast<std::size_t>(sorted_[static_cast<std::size_t>(k)]);
        const Eigen::Vector2d d = q - ref_[i];
        const double d2 = d.squaredNorm();
        if (d2 > r2) continue;
        if (has_normal_[i]) {
          // Point to line, but only within the reach of the points the line
          // was fitted on (past a corner or an edge the line is not there).
          const Eigen::Vector2d& n = normal_[i];
          const double along = std::abs(n.x() * d.y() - n.y() * d.x());
          const double across = std::abs(n.dot(d));
          if (along <= line_reach_[i] && across < best_line) {
            best_line = across;
            best.index = static_cast<int>(i);
            best.line = true;
          }
        } else if (allow_point && d2 < best_point2) {
          best_point2 = d2;
          best_point = static_cast<int>(i);
        }
      }
    }
  }
  if (best.index < 0 && best_point >= 0) {
    best.index = best_point;
    best.line = false;
  }
  return best;
}

MatchResult ScanMatcher::match(const LevelPoints& current, const Pose2& initial_guess) const {
  MatchResult result;
  result.motion = initial_guess;
  if (ref_count_ == 0 || current.count == 0) return result;

  Eigen::Vector3d x(initial_guess.x, initial_guess.y, initial_guess.yaw);
  const Eigen::Vector3d x0 = x;
  const Eigen::Matrix3d prior = config_.prior_weight * Eigen::Matrix3d::Identity();
  double radius = config_.max_correspondence;
  Eigen::Matrix3d H_data = Eigen::Matrix3d::Zero();
  // Point-to-point terms are biased by the scan's sampling (up to half the
  // beam spacing); use them only where lines are too rare to constrain the match.
  const bool use_point_to_point = normal_count_ < ref_count_ / 4;

  // Residuals of the last iteration: their robust scale sets the next
  // iteration's trimming threshold, so matches to a surface the reference
  // never saw (a scan edge, an occlusion) stop pulling once the rest agree.
  std::array<double, 2 * kMaxBeams> residuals;
  double trim = config_.max_correspondence;
  Eigen::Vector3d prev_step = Eigen::Vector3d::Zero();

  for (int it = 0; it < config_.max_iterations; ++it) {
    int n_res = 0;
    const double c = std::cos(x(2)), s = std::sin(x(2));
    Eigen::Matrix2d R;
    R << c, -s, s, c;
    const Eigen::Vector2d t = x.head<2>();
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    int matched = 0, inliers = 0;
    double sq = 0;
    for (int i = 0; i < current.count; ++i) {
      const Eigen::Vector2d rq = R * current.p[static_cast<std::size_t>(i)];
      const Eigen::Vector2d q = rq + t;
      const Candidate cand = correspondence(q, radius, use_point_to_point);
      const int j = cand.index;
      if (j < 0) continue;
      ++matched;
      const auto uj = static_cast<std::size_t>(j);
      const Eigen::Vector2d d = q - ref_[uj];
      const Eigen::Vector2d perp(-rq.y(), rq.x());  // d(R q)/d yaw
      auto add = [&](const Eigen::Vector2d& n, double r) {
        residuals[static_cast<std::size_t>(n_res++)] = std::abs(r);
        if (std::abs(r) > trim) return;
        const Eigen::Vector3d J(n.x(), n.y(), n.dot(perp));
        const double w = std::abs(r) <= config_.huber ? 1.0 : config_.huber / std::abs(r);
        H += w * J * J.transpose();
        g += w * J * r;
        if (std::abs(r) <= trim) {
          ++inliers;
          sq += r * r;
        }
      };
      if (cand.line) {
        add(normal_[uj], normal_[uj].dot(d));
      } else {  // point to point: both axes
        add(Eigen::Vector2d::UnitX(), d.x());
        add(Eigen::Vector2d::UnitY(), d.y());
      }
    }
    result.correspondences = matched;
    result.inliers = inliers;
    result.rms_residual = inliers ? std::sqrt(sq / inliers) : 0.0;
    result.iterations = it + 1;
    if (matched < 3) return result;
    H_data = H;
    if (n_res > 0) {
      std::nth_element(residuals.begin(), residuals.begin() + n_res / 2, residuals.begin() + n_res);
      const double sigma = 1.4826 * residuals[static_cast<std::size_t>(n_res / 2)];
      trim = std::max(config_.trim_sigmas * sigma, config_.min_trim);
    }
    // A weak prior towards the initial guess keeps unobservable directions where they were.
    const Eigen::Matrix3d A = H + prior;
    const Eigen::Vector3d b = g + prior * (x - x0);
    const Eigen::Vector3d step = -A.lu().solve(b);
    x += step;
    x(2) = wrap_angle(x(2));
    // A two-cycle: one correspondence flips in and out at the trimming
    // threshold and the solution hops between two nearby fixed points. Settle
    // in the middle.
    if (radius <= config_.min_correspondence && step.norm() < 1e-3 && (step + prev_step).norm() < 0.1 * step.norm()) {
      x -= 0.5 * step;
      result.converged = true;
      result.iterations = it + 1;
      break;
    }
    prev_step = step;
    const bool small = step.head<2>().norm() < config_.converged_step && std::abs(step(2)) < config_.converged_step;
    if (small && radius <= config_.min_correspondence) {
      result.converged = true;
      break;
    }
    radius = std::max(config_.min_correspondence, radius * 0.7);
  }
  result.motion = Pose2{x(0), x(1), x(2)};

  // Observability: the translation information once the rotation is
  // marginalised (Schur complement), and its weakest direction.
  const double h_rr = std::max(H_data(2, 2), 1e-12);
  const Eigen::Matrix2d S = H_data.topLeftCorner<2, 2>() - H_data.topRightCorner<2, 1>() * H_data.bottomLeftCorner<1, 2>() / h_rr;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(S);
  const double l_min = std::max(eig.eigenvalues()(0), 0.0);
  const double l_max = std::max(eig.eigenvalues()(1), 1e-12);
  result.information_ratio = l_min / l_max;
  result.weakest_information = l_min;
  result.degenerate =
      result.information_ratio < config_.degeneracy_ratio || l_min < config_.min_direction_information;
  result.unobservable_direction = eig.eigenvectors().col(0).normalized();

  // Covariance: per-point noise sigma^2 times the inverse information; along a
  // degenerate direction, the information there is replaced by a fixed large variance.
  const double sigma = std::max(result.rms_residual, config_.min_sigma);
  Eigen::Matrix3d info = H_data / (sigma * sigma);
  if (result.degenerate) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v.head<2>() = result.unobservable_direction;
    info += v * v.transpose() / config_.unobservable_variance;
  }
  info += 1e-9 * Eigen::Matrix3d::Identity();
  result.covariance = info.inverse();
  if (result.degenerate) {
    // Make the reported variance along the weak direction at least the stated one.
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    v.head<2>() = result.unobservable_direction;
    const double along = v.dot(result.covariance * v);
    if (along < config_.unobservable_variance) result.covariance += (config_.unobservable_variance - along) * v * v.transpose();
  }
  return result;
}

}  // namespace estimation::laser
