#pragma once
// A laser scan as the estimators see it, and its conversion to 2D points in
// the level body frame (roll and pitch removed, yaw kept), so that vertical
// walls line up from scan to scan however the vehicle tilts.
//
// Platform-free: the driver's scan type converts to ScanView without a copy.
#include <array>
#include <cstdint>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace estimation::laser {

using TimeNs = std::int64_t;

// Capacity of every fixed-size scan buffer: the URG-04LX has 769 steps; a
// UTM-30LX would have 1081.
inline constexpr int kMaxBeams = 1088;

struct ScanView {
  TimeNs t = 0;                      // time the scan was measured
  std::span<const float> ranges;     // metres; <= 0, NaN or inf: no return
  double angle_min = 0.0;            // angle of ranges[0] in the sensor frame, CCW from x [rad]
  double angle_increment = 0.0;      // [rad]
};

struct ScanGeometry {
  Eigen::Isometry3d T_BL = Eigen::Isometry3d::Identity();  // the laser's pose in the body frame
  double min_range = 0.06;  // URG-04LX: 20 mm; closer than the frame's own arms is not the world
  double max_range = 5.5;
};

// Points of one scan in the level frame: x forward, y left in the horizontal
// plane through the body origin. beam[i] is the index in the scan it came
// from; the points keep the scan's angular order.
struct LevelPoints {
  int count = 0;
  std::array<Eigen::Vector2d, kMaxBeams> p;
  std::array<std::int16_t, kMaxBeams> beam;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // the laser's own position in the level frame
};

// Converts the beams in [first_beam, last_beam] (inclusive; -1: the whole
// scan) that have a valid range. Roll and pitch in radians (R = Ry(p) Rx(r)).
void to_level_points(const ScanView& scan, const ScanGeometry& geometry, double roll, double pitch,
                     LevelPoints& out, int first_beam = 0, int last_beam = -1);

// Rotation that removes roll and pitch: R = Ry(pitch) Rx(roll).
Eigen::Matrix3d tilt_rotation(double roll, double pitch);

}  // namespace estimation::laser
