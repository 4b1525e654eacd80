#include "firmware/vehicle_config.hpp"

#include <algorithm>

namespace firmware {

drivers::urg::UrgDriverConfig pelican_urg_config() { return drivers::urg::UrgDriverConfig{}; }

estimation::fusion::FusionConfig pelican_fusion_config(const drivers::urg::UrgDriverConfig& urg, bool camera) {
  estimation::fusion::FusionConfig c;
  // The scanner 5 cm above the body origin, level, facing forward.
  c.laser_odometer.geometry.T_BL = Eigen::Isometry3d::Identity();
  c.laser_odometer.geometry.T_BL.translation() = Eigen::Vector3d(0.0, 0.0, 0.05);
  const int first = urg.first_step;
  const auto index = [first](int step) { return step - first; };
  // Match on the beams between the mirror sectors.
  c.laser_odometer.first_beam = index(urg.mirror_a.last + 1);
  c.laser_odometer.last_beam = index(urg.mirror_b.first - 1);
  c.mirror_heights = true;
  // Mirrors 5 cm from the scanner, behind it to the left and right, deflecting straight down.
  c.mirror.sector[0] = {index(urg.mirror_a.first), index(urg.mirror_a.last), Eigen::Vector3d(-0.020, -0.046, 0.05),
                        Eigen::Vector3d(0.0, 0.0, -1.0), 0.05};
  c.mirror.sector[1] = {index(urg.mirror_b.first), index(urg.mirror_b.last), Eigen::Vector3d(-0.020, 0.046, 0.05),
                        Eigen::Vector3d(0.0, 0.0, -1.0), 0.05};
  // No base-station link in this image yet.
  c.enabled[static_cast<std::size_t>(estimation::fusion::Source::ground_camera)] = camera;
  c.enabled[static_cast<std::size_t>(estimation::fusion::Source::tracker)] = false;
  c.enabled[static_cast<std::size_t>(estimation::fusion::Source::rangefinder)] = false;
  return c;
}

void horizontal_beams(const hal::replay::LaserCalibration& l, int& first, int& last) {
  first = 0;
  last = l.beams - 1;
  for (int k = 0; k < l.mirror_count && k < 2; ++k) {
    const auto& m = l.mirror[k];
    if (m.last_beam < l.beams / 2) {
      first = std::max(first, m.last_beam + 1);
    } else {
      last = std::min(last, m.first_beam - 1);
    }
  }
}

void apply_laser_calibration(const hal::replay::LaserCalibration& l, estimation::fusion::FusionConfig& c) {
  c.laser_odometer.geometry.T_BL = l.T_BL;
  c.laser_odometer.geometry.min_range = std::max(l.min_range, c.laser_odometer.geometry.min_range);
  c.laser_odometer.geometry.max_range = l.max_range;
  // Match on the beams between the mirror sectors (they look at the floor).
  horizontal_beams(l, c.laser_odometer.first_beam, c.laser_odometer.last_beam);
  c.mirror_heights = l.mirror_count > 0;
  for (int k = 0; k < 2; ++k) {
    const auto& m = l.mirror[k];
    c.mirror.sector[k] = {m.first_beam, m.last_beam, m.origin_B, m.direction_B, m.range_offset};
  }
  if (l.mirror_count == 1) c.mirror.sector[1] = c.mirror.sector[0];
  c.mirror.min_range = l.min_range;
  c.mirror.max_range = l.max_range;
}

estimation::vo::CameraModel camera_model_of(const hal::replay::CameraCalibration& c) {
  return c;  // the calibration is the model plus its rate and mounting
}

}  // namespace firmware
