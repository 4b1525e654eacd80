#include "firmware/vehicle_config.hpp"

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

estimation::vo::CameraModel camera_model_of(const hal::replay::CameraCalibration& c) {
  estimation::vo::CameraModel m;
  m.fu = c.fu;
  m.fv = c.fv;
  m.cu = c.cu;
  m.cv = c.cv;
  m.k1 = c.k1;
  m.k2 = c.k2;
  m.p1 = c.p1;
  m.p2 = c.p2;
  m.width = c.width;
  m.height = c.height;
  return m;
}

}  // namespace firmware
