#include "estimation/laser/scan_points.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

using estimation::laser::LevelPoints;
using estimation::laser::ScanGeometry;
using estimation::laser::ScanView;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("level points of a pitched scanner land on the vertical wall it sees") {
  // Four beams: forward, left, backward-left (invalid), right. Walls: x = 2 and y = 3, y = -1.5.
  const double pitch = 10.0 * kPi / 180, roll = -6.0 * kPi / 180;
  // Beam directions in the level frame: R * (cos a, sin a, 0). For a vertical wall
  // at horizontal distance D along the level direction, range = D / |horizontal part|.
  const Eigen::Matrix3d R = estimation::laser::tilt_rotation(roll, pitch);
  auto range_to = [&](double a, int axis, double dist) {
    const Eigen::Vector3d d = R * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    return static_cast<float>(dist / std::abs(d(axis)));
  };
  std::vector<float> ranges = {range_to(0, 0, 2.0), range_to(kPi / 2, 1, 3.0), 0.0f, range_to(-kPi / 2, 1, 1.5)};
  ScanView scan{0, ranges, 0.0, kPi / 2};
  scan.angle_min = 0;
  // Beam 3 is at 3*pi/2 == -pi/2.
  LevelPoints pts;
  estimation::laser::to_level_points(scan, ScanGeometry{}, roll, pitch, pts);
  REQUIRE(pts.count == 3);  // the zero range is no return
  CHECK(pts.p[0].x() == Approx(2.0).epsilon(1e-6));
  CHECK(pts.p[1].y() == Approx(3.0).epsilon(1e-6));
  CHECK(pts.p[2].y() == Approx(-1.5).epsilon(1e-6));
  CHECK(pts.beam[2] == 3);
}

TEST_CASE("level points honour the scanner's mounting offset and a beam window") {
  ScanGeometry g;
  g.T_BL.translation() = Eigen::Vector3d(0.1, 0.0, 0.05);
  std::vector<float> ranges = {1.0f, 1.0f, 1.0f};
  ScanView scan{0, ranges, -kPi / 2, kPi / 2};
  LevelPoints pts;
  estimation::laser::to_level_points(scan, g, 0, 0, pts, 1, 1);
  REQUIRE(pts.count == 1);
  CHECK(pts.p[0].x() == Approx(1.1));
  CHECK(pts.p[0].y() == Approx(0.0).margin(1e-12));
  CHECK(pts.origin.x() == Approx(0.1));
}

TEST_CASE("level points drop ranges outside the valid interval and non-finite ones") {
  std::vector<float> ranges = {0.01f, std::nanf(""), INFINITY, 9.0f, 2.0f};
  ScanView scan{0, ranges, 0.0, 0.1};
  LevelPoints pts;
  estimation::laser::to_level_points(scan, ScanGeometry{}, 0, 0, pts);
  REQUIRE(pts.count == 1);
  CHECK(pts.beam[0] == 4);
}
