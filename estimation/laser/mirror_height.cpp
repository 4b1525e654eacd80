#include "estimation/laser/mirror_height.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace estimation::laser {
namespace {

double median_in_place(double* v, int n) {
  std::nth_element(v, v + n / 2, v + n);
  const double hi = v[n / 2];
  if (n % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v, v + n / 2));
}

}  // namespace

const char* to_string(HeightReason reason) {
  switch (reason) {
    case HeightReason::ok: return "ok";
    case HeightReason::no_readings: return "no valid mirror readings";
    case HeightReason::gated: return "reading rejected by the innovation gate";
    case HeightReason::reset: return "persistent step accepted (filter reset)";
  }
  return "unknown";
}

MirrorHeightEstimator::MirrorHeightEstimator(MirrorHeightConfig config) : config_(config) {}

void MirrorHeightEstimator::reset() {
  initialised_ = false;
  gated_in_a_row_ = 0;
}

bool MirrorHeightEstimator::sector_height(const ScanView& scan, const MirrorSector& s, const Eigen::Matrix3d& R,
                                          double& h, double& spread, int& used) {
  std::array<double, kMaxBeams> v;
  int n = 0;
  const int last = std::min(s.last_beam, static_cast<int>(scan.ranges.size()) - 1);
  const Eigen::Vector3d o = R * s.origin_B;
  const Eigen::Vector3d d = R * s.direction_B.normalized();
  for (int i = std::max(0, s.first_beam); i <= last && n < kMaxBeams; ++i) {
    const double r = static_cast<double>(scan.ranges[static_cast<std::size_t>(i)]);
    if (!std::isfinite(r) || r < config_.min_range || r > config_.max_range) continue;
    v[static_cast<std::size_t>(n++)] = -(o.z() + (r - s.range_offset) * d.z());
  }
  used = 0;
  if (n < config_.min_readings) return false;
  std::array<double, kMaxBeams> work;
  std::copy_n(v.begin(), n, work.begin());
  const double med = median_in_place(work.data(), n);
  for (int i = 0; i < n; ++i) work[static_cast<std::size_t>(i)] = std::abs(v[static_cast<std::size_t>(i)] - med);
  const double mad = std::max(1.4826 * median_in_place(work.data(), n), config_.min_spread);
  double sum = 0, sq = 0;
  for (int i = 0; i < n; ++i) {
    const double x = v[static_cast<std::size_t>(i)];
    if (std::abs(x - med) > config_.mad_gate * mad) {
      ++counters_.outlier_readings;
      continue;
    }
    sum += x;
    sq += x * x;
    ++used;
  }
  if (used < config_.min_readings) return false;
  h = sum / used;
  spread = std::max(std::sqrt(std::max(sq / used - h * h, 0.0)), config_.min_spread);
  return true;
}

HeightEstimate MirrorHeightEstimator::process(const ScanView& scan, double roll, double pitch) {
  ++counters_.scans;
  HeightEstimate out;
  out.t = scan.t;
  const Eigen::Matrix3d R = tilt_rotation(roll, pitch);

  double h[2] = {0, 0}, spread[2] = {0, 0};
  bool ok[2] = {false, false};
  for (int k = 0; k < 2; ++k) {
    ok[k] = sector_height(scan, config_.sector[k], R, h[k], spread[k], out.readings[k]);
    out.sector_height[k] = ok[k] ? h[k] : 0.0;
  }

  // Predict.
  const double dt = initialised_ ? static_cast<double>(scan.t - last_t_) * 1e-9 : 0.0;
  if (initialised_ && (dt < 0 || dt > config_.max_dt)) initialised_ = false;
  if (initialised_) {
    Eigen::Matrix2d F;
    F << 1, dt, 0, 1;
    const double q = config_.process_accel * config_.process_accel;
    Eigen::Matrix2d Q;
    Q << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
    x_ = F * x_;
    P_ = F * P_ * F.transpose() + q * Q;
  }
  last_t_ = scan.t;

  // Combine the sectors.
  double z = 0, var = 0;
  if (ok[0] && ok[1]) {
    // Closer than the agreement, or than agreement_sigmas times the
    // difference's own noise (each sector's mean: spread / sqrt(readings);
    // it grows with the range: 4 m up, 1 % of it a beam).
    const double se0 = spread[0] / std::sqrt(static_cast<double>(out.readings[0]));
    const double se1 = spread[1] / std::sqrt(static_cast<double>(out.readings[1]));
    const double agreement =
        std::max(config_.sector_agreement, config_.agreement_sigmas * std::sqrt(se0 * se0 + se1 * se1));
    if (std::abs(h[0] - h[1]) <= agreement) {
      const double w0 = 1 / (spread[0] * spread[0]), w1 = 1 / (spread[1] * spread[1]);
      z = (w0 * h[0] + w1 * h[1]) / (w0 + w1);
      var = 1 / (w0 + w1);
      out.sectors_used = 2;
    } else {
      // One sector sees a frame or clutter: trust the one nearer the prediction,
      // or, with no prediction yet, the farther floor (clutter only shortens ranges).
      ++counters_.disagreements;
      out.sectors_disagree = true;
      int k = h[0] > h[1] ? 0 : 1;
      if (initialised_) k = std::abs(h[0] - x_(0)) < std::abs(h[1] - x_(0)) ? 0 : 1;
      z = h[k];
      var = spread[k] * spread[k];
      out.sectors_used = 1;
    }
  } else if (ok[0] || ok[1]) {
    const int k = ok[0] ? 0 : 1;
    z = h[k];
    var = spread[k] * spread[k];
    out.sectors_used = 1;
  }

  if (out.sectors_used == 0) {
    ++counters_.no_readings;
    out.reason = HeightReason::no_readings;
    out.height = x_(0);
    out.vertical_speed = x_(1);
    out.sigma = initialised_ ? std::sqrt(P_(0, 0)) : 0.0;
    return out;
  }
  out.raw_height = z;

  if (!initialised_) {
    x_ = Eigen::Vector2d(z, 0);
    P_ = Eigen::Vector2d(var, config_.initial_speed_sigma * config_.initial_speed_sigma).asDiagonal();
    initialised_ = true;
    gated_in_a_row_ = 0;
    out.valid = true;
    out.reason = HeightReason::ok;
  } else {
    const double innovation = z - x_(0);
    const double S = P_(0, 0) + var;
    // While readings are being gated the filter coasts and its uncertainty
    // grows; hold the gate where it was at the first rejection, or a few
    // scans of coasting would open it to any obstacle.
    double gate = std::max(config_.gate_sigma * std::sqrt(S), config_.min_gate);
    if (gated_in_a_row_ > 0) gate = held_gate_;
    else held_gate_ = gate;
    if (std::abs(innovation) > gate) {
      ++gated_in_a_row_;
      ++counters_.gated;
      if (gated_in_a_row_ >= config_.accept_after) {
        // The step has persisted: it is the floor now.
        ++counters_.resets;
        x_ = Eigen::Vector2d(z, 0);
        P_ = Eigen::Vector2d(var, config_.initial_speed_sigma * config_.initial_speed_sigma).asDiagonal();
        gated_in_a_row_ = 0;
        out.valid = true;
        out.reason = HeightReason::reset;
      } else {
        out.reason = HeightReason::gated;
      }
    } else {
      gated_in_a_row_ = 0;
      const Eigen::Vector2d K = P_.col(0) / S;
      x_ += K * innovation;
      P_ -= K * P_.row(0);
      out.valid = true;
      out.reason = HeightReason::ok;
    }
  }
  out.height = x_(0);
  out.vertical_speed = x_(1);
  out.sigma = std::sqrt(std::max(P_(0, 0), 0.0));
  return out;
}

}  // namespace estimation::laser
