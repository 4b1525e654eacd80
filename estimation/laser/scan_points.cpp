#include "estimation/laser/scan_points.hpp"

#include <cmath>

namespace estimation::laser {

Eigen::Matrix3d tilt_rotation(double roll, double pitch) {
  return (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void to_level_points(const ScanView& scan, const ScanGeometry& geometry, double roll, double pitch,
                     LevelPoints& out, int first_beam, int last_beam) {
  const int n = static_cast<int>(scan.ranges.size());
  if (last_beam < 0 || last_beam >= n) last_beam = n - 1;
  if (first_beam < 0) first_beam = 0;
  const Eigen::Matrix3d R = tilt_rotation(roll, pitch);
  const Eigen::Matrix3d R_L = R * geometry.T_BL.linear();
  const Eigen::Vector3d o = R * geometry.T_BL.translation();
  out.origin = o.head<2>();
  out.count = 0;
  for (int i = first_beam; i <= last_beam && out.count < kMaxBeams; ++i) {
    const double r = static_cast<double>(scan.ranges[static_cast<std::size_t>(i)]);
    if (!std::isfinite(r) || r < geometry.min_range || r > geometry.max_range) continue;
    const double a = scan.angle_min + scan.angle_increment * i;
    const Eigen::Vector3d p = o + R_L * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
    out.p[static_cast<std::size_t>(out.count)] = p.head<2>();
    out.beam[static_cast<std::size_t>(out.count)] = static_cast<std::int16_t>(i);
    ++out.count;
  }
}

}  // namespace estimation::laser
