#include "hal/sim/laser/laser_scanner.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "hal/kit/random.hpp"

namespace hal::sim::laser {

double LaserScanner::exact_range(const CargoHold& hold, const Eigen::Isometry3d& T_WB, int beam) const {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  const replay::LaserCalibration& c = model_.calibration;
  if (beam < model_.first_measured || beam > model_.last_measured || beam < 0 || beam >= c.beams) return kNone;
  Eigen::Vector3d o, d;
  double offset = 0.0;
  bool deflected = false;
  for (int k = 0; k < c.mirror_count && k < 2; ++k) {
    const replay::MirrorBeams& m = c.mirror[k];
    if (beam >= m.first_beam && beam <= m.last_beam) {
      o = T_WB * m.origin_B;
      d = T_WB.linear() * m.direction_B.normalized();
      offset = m.range_offset;
      deflected = true;
    }
  }
  if (!deflected) {
    const double a = c.angle_min + c.angle_increment * beam;
    const Eigen::Isometry3d T_WL = T_WB * c.T_BL;
    o = T_WL.translation();
    d = T_WL.linear() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
  }
  const RayHit h = cast_ray(hold, o, d);
  if (!h.hit()) return kNone;
  const double cos_incidence = -d.dot(h.normal);
  if (cos_incidence < std::cos(model_.noise.grazing_limit_deg * std::numbers::pi / 180.0)) return kNone;
  const double r = offset + h.range;
  if (r < c.min_range || r > c.max_range) return kNone;
  return r;
}

replay::ScanRecord LaserScanner::scan(const CargoHold& hold, TimeNs t, const Eigen::Isometry3d& T_WB,
                                      std::uint64_t noise_seed) const {
  const replay::LaserCalibration& c = model_.calibration;
  kit::Random rng(noise_seed);  // the same noise on every platform
  replay::ScanRecord s;
  s.t = t;
  s.ranges.assign(static_cast<std::size_t>(c.beams), std::numeric_limits<float>::quiet_NaN());
  for (int i = 0; i < c.beams; ++i) {
    double r = exact_range(hold, T_WB, i);
    if (!std::isfinite(r)) continue;
    // Both draws for every beam that returns, so one beam's dropout does not shift the others' noise.
    const double n = rng.normal();
    const bool lost = rng.uniform() < model_.noise.dropout;
    if (lost) continue;
    r += n * std::max(model_.noise.noise_floor, model_.noise.noise_fraction * r);
    if (r < c.min_range || r > c.max_range) continue;
    s.ranges[static_cast<std::size_t>(i)] = static_cast<float>(r);
  }
  return s;
}

}  // namespace hal::sim::laser
