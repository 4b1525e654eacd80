// The floor footprint of a downward image, worked out by hand for a pinhole
// camera 2 m above the floor, mounted as firmware/vehicles/pelican.yaml
// mounts the downward camera (image x to the vehicle's right, image y to
// its back).
#include <catch2/catch.hpp>
#include <cmath>

#include "payload/catalog/floor_footprint.hpp"

using payload::catalog::body_pose;
using payload::catalog::CaptureRecord;
using payload::catalog::DownCamera;
using payload::catalog::floor_footprint;
using payload::catalog::sees_floor_point;

namespace {

// 640x480, f = 400 px, no distortion: at 2 m the picture spans 3.2 m along
// image x and 2.4 m along image y.
DownCamera pinhole_down() {
  DownCamera c;
  c.model.fu = c.model.fv = 400.0;
  c.model.cu = 319.5;
  c.model.cv = 239.5;
  c.model.width = 640;
  c.model.height = 480;
  Eigen::Matrix3d R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  c.T_BS.linear() = R;
  c.T_BS.translation() = Eigen::Vector3d(0.06, -0.03, -0.08);
  return c;
}

CaptureRecord at(double x, double y, double z, double yaw) {
  CaptureRecord r;
  r.position = Eigen::Vector3d(x, y, z);
  r.yaw = yaw;
  return r;
}

}  // namespace

TEST_CASE("a level camera 2 m up sees the floor 1.6 m to either side along image x and 1.2 m along image y",
          "[catalog][footprint]") {
  const DownCamera cam = pinhole_down();
  // Body at (2, 3, 2.08): the camera is at (2.06, 2.97, 2.0).
  const auto T = body_pose(at(2.0, 3.0, 2.08, 0.0));
  const Eigen::Vector2d c(2.06, 2.97);
  CHECK(sees_floor_point(cam, T, c));
  // Image x is the vehicle's right (-y in W at yaw 0).
  CHECK(sees_floor_point(cam, T, c + Eigen::Vector2d(0, -1.55)));
  CHECK_FALSE(sees_floor_point(cam, T, c + Eigen::Vector2d(0, -1.65)));
  CHECK(sees_floor_point(cam, T, c + Eigen::Vector2d(0, 1.55)));
  CHECK_FALSE(sees_floor_point(cam, T, c + Eigen::Vector2d(0, 1.65)));
  // Image y is the vehicle's back.
  CHECK(sees_floor_point(cam, T, c + Eigen::Vector2d(1.15, 0)));
  CHECK_FALSE(sees_floor_point(cam, T, c + Eigen::Vector2d(1.25, 0)));
  CHECK(sees_floor_point(cam, T, c + Eigen::Vector2d(-1.15, 0)));
  CHECK_FALSE(sees_floor_point(cam, T, c + Eigen::Vector2d(-1.25, 0)));
}

TEST_CASE("the footprint turns with the yaw", "[catalog][footprint]") {
  const DownCamera cam = pinhole_down();
  // Yaw 90 deg: the body's x is W's y, its right (image x) is W's +x; the camera at (2.03, 3.06).
  const auto T = body_pose(at(2.0, 3.0, 2.08, M_PI / 2));
  const Eigen::Vector2d c(2.03, 3.06);
  CHECK(sees_floor_point(cam, T, c + Eigen::Vector2d(1.55, 0)));
  CHECK_FALSE(sees_floor_point(cam, T, c + Eigen::Vector2d(1.65, 0)));
  CHECK(sees_floor_point(cam, T, c + Eigen::Vector2d(0, 1.15)));
  CHECK_FALSE(sees_floor_point(cam, T, c + Eigen::Vector2d(0, 1.25)));
}

TEST_CASE("the footprint's corners are where the corner pixels' rays meet the floor", "[catalog][footprint]") {
  const DownCamera cam = pinhole_down();
  std::array<Eigen::Vector2d, 4> corners;
  REQUIRE(floor_footprint(cam, body_pose(at(2.0, 3.0, 2.08, 0.0)), corners));
  // Top-left pixel edge: normalised (-0.8, -0.6), in W the ray (0.6, 0.8, -1), 2 m down.
  CHECK(corners[0].x() == Approx(2.06 + 1.2));
  CHECK(corners[0].y() == Approx(2.97 + 1.6));
  // Top-right: (0.8, -0.6) -> (0.6, -0.8, -1).
  CHECK(corners[1].x() == Approx(2.06 + 1.2));
  CHECK(corners[1].y() == Approx(2.97 - 1.6));
  // Bottom-right: (0.8, 0.6) -> (-0.6, -0.8, -1).
  CHECK(corners[2].x() == Approx(2.06 - 1.2));
  CHECK(corners[2].y() == Approx(2.97 - 1.6));
  CHECK(corners[3].x() == Approx(2.06 - 1.2));
  CHECK(corners[3].y() == Approx(2.97 + 1.6));
}

TEST_CASE("a camera looking up or below the floor sees no floor point and has no footprint", "[catalog][footprint]") {
  const DownCamera cam = pinhole_down();
  CaptureRecord r = at(2.0, 3.0, 2.08, 0.0);
  r.roll = M_PI;  // upside down: the camera looks at the ceiling
  std::array<Eigen::Vector2d, 4> corners;
  CHECK_FALSE(sees_floor_point(cam, body_pose(r), Eigen::Vector2d(2.06, 3.03)));
  CHECK_FALSE(floor_footprint(cam, body_pose(r), corners));
  CHECK_FALSE(sees_floor_point(cam, body_pose(at(2.0, 3.0, -1.0, 0.0)), Eigen::Vector2d(2.06, 2.97)));
}

TEST_CASE("a point beyond the field of view that the lens polynomial folds back into the picture is not seen",
          "[catalog][footprint]") {
  DownCamera cam = pinhole_down();
  cam.model.fu = cam.model.fv = 1000.0;  // corners at distorted radius 0.4, undistorted about 0.44
  cam.model.k1 = -0.5;                   // r_d = r (1 - 0.5 r^2): r = 1.3 maps to 0.2 (inside the picture)
  const auto T = body_pose(at(2.0, 3.0, 2.08, 0.0));
  const Eigen::Vector2d c(2.06, 2.97);
  Eigen::Vector2d px;
  // Normalised (1.3, 0) is 2.6 m to the right (W -y) of the camera, 2 m down.
  REQUIRE(hal::kit::project(cam.model, Eigen::Vector3d(2.6, 0.0, 2.0), px));
  REQUIRE(px.x() < 640);  // the polynomial alone would put it in the picture
  CHECK_FALSE(sees_floor_point(cam, T, c + Eigen::Vector2d(0, -2.6)));
  CHECK(sees_floor_point(cam, T, c + Eigen::Vector2d(0, -0.6)));  // normalised 0.3: distorted 0.29, inside
}

TEST_CASE("the centre ray of a level camera meets the floor below it", "[catalog][footprint]") {
  const DownCamera cam = pinhole_down();
  Eigen::Vector2d c;
  REQUIRE(payload::catalog::centre_floor_point(cam, body_pose(at(2.0, 3.0, 2.08, 0.0)), c));
  CHECK(c.x() == Approx(2.06));
  CHECK(c.y() == Approx(2.97));
  CaptureRecord tilted = at(2.0, 3.0, 2.08, 0.0);
  tilted.pitch = 0.1;  // nose down (Ry(+pitch)): the belly, and the camera, face back (-x)
  REQUIRE(payload::catalog::centre_floor_point(cam, body_pose(tilted), c));
  CHECK(c.x() == Approx(2.0 + 0.06 * std::cos(0.1) - 0.08 * std::sin(0.1) - (2.08 - 0.06 * std::sin(0.1) - 0.08 * std::cos(0.1)) * std::tan(0.1)));
  CHECK(c.x() < 2.06 - 0.15);
}

TEST_CASE("footprint overlap: areas of squares by hand, either orientation, disjoint and nested", "[catalog][footprint]") {
  using V = Eigen::Vector2d;
  using Q = std::array<V, 4>;
  const Q unit{V(0, 0), V(1, 0), V(1, 1), V(0, 1)};
  const Q shifted{V(0.5, 0.25), V(1.5, 0.25), V(1.5, 1.25), V(0.5, 1.25)};
  const Q clockwise{V(0.5, 1.25), V(1.5, 1.25), V(1.5, 0.25), V(0.5, 0.25)};
  const Q far{V(3, 3), V(4, 3), V(4, 4), V(3, 4)};
  const Q inner{V(0.25, 0.25), V(0.75, 0.25), V(0.75, 0.75), V(0.25, 0.75)};
  // Half-diagonal 0.75 about the square's centre: its four tips, triangles of 0.0625, stick out.
  const Q diamond{V(0.5, -0.25), V(1.25, 0.5), V(0.5, 1.25), V(-0.25, 0.5)};
  CHECK(payload::catalog::polygon_area(unit) == Approx(1.0));
  CHECK(payload::catalog::polygon_area(clockwise) == Approx(1.0));
  CHECK(payload::catalog::overlap_area(unit, shifted) == Approx(0.5 * 0.75));
  CHECK(payload::catalog::overlap_area(unit, clockwise) == Approx(0.5 * 0.75));
  CHECK(payload::catalog::overlap_area(clockwise, unit) == Approx(0.5 * 0.75));
  CHECK(payload::catalog::overlap_area(unit, far) == 0.0);
  CHECK(payload::catalog::overlap_area(unit, inner) == Approx(0.25));
  CHECK(payload::catalog::overlap_area(inner, unit) == Approx(0.25));
  CHECK(payload::catalog::polygon_area(diamond) == Approx(1.125));
  CHECK(payload::catalog::overlap_area(unit, diamond) == Approx(1.125 - 4 * 0.0625));
  CHECK(payload::catalog::overlap_area(diamond, unit) == Approx(1.125 - 4 * 0.0625));
}

TEST_CASE("footprint intersection: a footprint across the hold's corner keeps only the part inside", "[catalog][footprint]") {
  using V = Eigen::Vector2d;
  using Q = std::array<V, 4>;
  const Q hold{V(0, 0), V(20, 0), V(20, 15), V(0, 15)};
  const Q across{V(18, -1), V(22, -1), V(22, 2), V(18, 2)};  // 4 x 3, a corner of 2 x 2 inside
  const std::vector<V> inside = payload::catalog::intersection(across, hold);
  REQUIRE(inside.size() >= 4);
  for (const V& p : inside) {
    CHECK(p.x() >= 18.0 - 1e-9);
    CHECK(p.x() <= 20.0 + 1e-9);
    CHECK(p.y() >= -1e-9);
    CHECK(p.y() <= 2.0 + 1e-9);
  }
  CHECK(payload::catalog::overlap_area(across, hold) == Approx(4.0));
  CHECK(payload::catalog::intersection(Q{V(30, 30), V(31, 30), V(31, 31), V(30, 31)}, hold).empty());
}
