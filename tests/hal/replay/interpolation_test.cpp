#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "hal/replay/interpolation.hpp"

using namespace hal::replay;
constexpr double kPi = std::numbers::pi;

TEST_CASE("yaw interpolates the short way across the +-pi wrap") {
  const std::vector<AttitudeSample> s = {{0, 0.0, 0.0, 3.1}, {10, 0.2, -0.2, -3.1}};
  const auto a = attitude_at(s, 5);
  REQUIRE(a);
  // Half-way between 3.1 and -3.1 the short way is pi, not 0.
  CHECK(std::abs(a->yaw) == Approx(kPi).margin(1e-12));
  CHECK(a->roll == Approx(0.1));
  CHECK(a->pitch == Approx(-0.1));
  const auto q = attitude_at(s, 2);
  REQUIRE(q);
  CHECK(q->yaw == Approx(3.1 + 0.2 * (2 * kPi - 6.2)));
}

TEST_CASE("height interpolates linearly and has no value outside its span or over a gap") {
  const std::vector<HeightSample> s = {{100, 1.0}, {200, 2.0}, {200 + kDefaultMaxGap + 1, 3.0}};
  REQUIRE(height_at(s, 125));
  CHECK(*height_at(s, 125) == Approx(1.25));
  REQUIRE(height_at(s, 100));
  CHECK(*height_at(s, 100) == Approx(1.0));
  REQUIRE(height_at(s, 200));  // an exact sample time needs no neighbour, even next to a gap
  CHECK(*height_at(s, 200) == Approx(2.0));
  CHECK_FALSE(height_at(s, 99).has_value());
  CHECK_FALSE(height_at(s, 300).has_value());  // inside the gap
  REQUIRE(height_at(s, 200 + kDefaultMaxGap + 1));
  CHECK(*height_at(s, 200 + kDefaultMaxGap + 1) == Approx(3.0));
  CHECK_FALSE(height_at(s, 200 + kDefaultMaxGap + 2).has_value());
}

TEST_CASE("ground-truth pose interpolates position linearly and orientation by slerp") {
  PoseSample a, b;
  a.t = 0;
  b.t = 1000;
  b.p = {2.0, -4.0, 1.0};
  b.q = quaternion_from_rpy(0.0, 0.0, 1.0);
  const auto m = pose_at({a, b}, 250);
  REQUIRE(m);
  CHECK(m->p.x() == Approx(0.5));
  CHECK(m->p.y() == Approx(-1.0));
  CHECK(rpy_from_quaternion(m->q)[2] == Approx(0.25));
}

TEST_CASE("roll, pitch, yaw round-trip through a quaternion in the Rz Ry Rx convention") {
  const double r = 0.1, p = -0.2, y = 2.9;
  const auto q = quaternion_from_rpy(r, p, y);
  const Eigen::Vector3d back = rpy_from_quaternion(q);
  CHECK(back[0] == Approx(r));
  CHECK(back[1] == Approx(p));
  CHECK(back[2] == Approx(y));
  // Rz Ry Rx: a small pitch tips body x toward world -z... body x = (cos p, 0, -sin p) at yaw 0.
  const Eigen::Vector3d bx = quaternion_from_rpy(0, 0.3, 0) * Eigen::Vector3d::UnitX();
  CHECK(bx.z() == Approx(-std::sin(0.3)));
}

TEST_CASE("imu_between returns the samples after t0 up to and including t1") {
  std::vector<ImuSample> s(5);
  for (int i = 0; i < 5; ++i) s[static_cast<std::size_t>(i)].t = i * 10;
  const auto b = imu_between(s, 10, 30);
  REQUIRE(b.size() == 2);
  CHECK(b[0].t == 20);
  CHECK(b[1].t == 30);
}
