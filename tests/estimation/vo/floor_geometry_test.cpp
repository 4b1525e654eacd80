#include <catch2/catch.hpp>

#include <cmath>

#include "estimation/vo/floor_geometry.hpp"
#include "tests/estimation/vo/synthetic_floor.hpp"

using namespace estimation::vo;

TEST_CASE("Level downward camera: a ray lands at height times its slope, offset by the mount") {
  const Eigen::Vector3d offset(0.05, 0.02, -0.08);
  const FloorProjector p(testing::downward_T_BS(offset), 0.0, 0.0, 1.5);
  // Camera 1.42 m above the floor. Image x is body -y, image y is body -x.
  Eigen::Vector2d f;
  REQUIRE(p.back_project({0.0, 0.0}, f));
  CHECK(f.x() == Approx(0.05));
  CHECK(f.y() == Approx(0.02));
  REQUIRE(p.back_project({0.1, -0.2}, f));
  CHECK(f.x() == Approx(0.05 + 0.2 * 1.42));
  CHECK(f.y() == Approx(0.02 - 0.1 * 1.42));
  CHECK(p.axis_range() == Approx(1.42));
}

TEST_CASE("Pitched body: the optical axis meets the floor at -h tan(pitch) behind") {
  const double pitch = 0.2, h = 1.0;
  const FloorProjector p(testing::downward_T_BS({0.0, 0.0, 0.0}), 0.0, pitch, h);
  Eigen::Vector2d f;
  double range = 0.0;
  REQUIRE(p.back_project({0.0, 0.0}, f, range));
  CHECK(f.x() == Approx(-h * std::tan(pitch)));
  CHECK(f.y() == Approx(0.0).margin(1e-12));
  CHECK(range == Approx(h / std::cos(pitch)));
}

TEST_CASE("Rolled body: the optical axis meets the floor at +h tan(roll) to the left") {
  // Positive roll turns body y (left) down... the -z axis then tilts towards +y.
  const double roll = 0.15, h = 2.0;
  const FloorProjector p(testing::downward_T_BS({0.0, 0.0, 0.0}), roll, 0.0, h);
  Eigen::Vector2d f;
  REQUIRE(p.back_project({0.0, 0.0}, f));
  CHECK(f.x() == Approx(0.0).margin(1e-12));
  CHECK(f.y() == Approx(h * std::tan(roll)));
}

TEST_CASE("Yaw rotates the back-projected point about the body's vertical") {
  const FloorProjector level(testing::downward_T_BS(), 0.03, -0.02, 1.2, 0.0);
  const FloorProjector yawed(testing::downward_T_BS(), 0.03, -0.02, 1.2, 0.7);
  Eigen::Vector2d a, b;
  REQUIRE(level.back_project({0.12, 0.3}, a));
  REQUIRE(yawed.back_project({0.12, 0.3}, b));
  const Eigen::Vector2d expect = Eigen::Rotation2Dd(0.7) * a;
  CHECK((b - expect).norm() < 1e-12);
}

TEST_CASE("General extrinsic (tilted forward camera): projection and back-projection agree") {
  // The paper's tilted camera: looking down and 30 degrees forward, offset l1..l3.
  Eigen::Isometry3d T = testing::downward_T_BS({0.1, -0.03, -0.05});
  T.linear() = Eigen::AngleAxisd(-0.5236, Eigen::Vector3d::UnitY()).toRotationMatrix() * T.linear();
  const FloorProjector p(T, 0.05, -0.04, 0.9);
  for (double x = -0.3; x <= 0.3; x += 0.1)
    for (double y = -0.2; y <= 0.2; y += 0.1) {
      Eigen::Vector2d f, xn;
      REQUIRE(p.back_project({x, y}, f));
      REQUIRE(p.project(f, xn));
      CHECK((xn - Eigen::Vector2d(x, y)).norm() < 1e-12);
    }
  // The optical axis now meets the floor ahead of the body: x > 0.
  Eigen::Vector2d centre;
  REQUIRE(p.back_project({0.0, 0.0}, centre));
  CHECK(centre.x() > 0.3);
}

TEST_CASE("A ray above the horizon, or a camera below the floor, does not reach the floor") {
  Eigen::Isometry3d T = testing::downward_T_BS({0.0, 0.0, 0.0});
  const FloorProjector p(T, 0.0, 1.5, 1.0);  // pitched 86 degrees: the camera looks backwards
  Eigen::Vector2d f;
  CHECK_FALSE(p.back_project({0.0, 2.0}, f));
  const FloorProjector under(testing::downward_T_BS({0.0, 0.0, -2.0}), 0.0, 0.0, 1.0);
  CHECK_FALSE(under.back_project({0.0, 0.0}, f));
}

TEST_CASE("rotation_rpy composes Rz Ry Rx and yaw_of reads the yaw back") {
  const Eigen::Matrix3d R = rotation_rpy(0.1, -0.2, 2.5);
  const Eigen::Matrix3d expect = (Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
  CHECK((R - expect).norm() < 1e-15);
  CHECK(yaw_of(R) == Approx(2.5));
  // A positive roll tips the body's y axis upwards: its z component is sin(roll).
  CHECK(rotation_rpy(0.3, 0.0, 0.0)(2, 1) == Approx(std::sin(0.3)));
}
