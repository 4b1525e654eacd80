// The pose at a frame's exposure time, from the recent poses.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "payload/catalog/pose_history.hpp"

using namespace payload::catalog;

namespace {
PoseSample sample(hal::TimeNs t, double x, double yaw, std::uint32_t sources = 1) {
  PoseSample s;
  s.t = t;
  s.position = Eigen::Vector3d(x, 2.0 * x, 1.5);
  s.yaw = yaw;
  s.position_valid = true;
  s.covariance = Eigen::Matrix4d::Identity() * (1.0 + x);
  s.sources = sources;
  return s;
}
}  // namespace

TEST_CASE("pose history: interpolates between the samples around a time", "[catalog][pose]") {
  PoseHistory h;
  PoseSample out;
  CHECK(h.at(5, out) == PoseLookup::empty);
  REQUIRE(h.add(sample(10'000'000, 1.0, 0.1, 1)));
  REQUIRE(h.add(sample(20'000'000, 2.0, 0.3, 2)));
  REQUIRE(h.at(12'500'000, out) == PoseLookup::found);
  CHECK(out.t == 12'500'000);
  CHECK(out.position.x() == Approx(1.25));
  CHECK(out.position.y() == Approx(2.5));
  CHECK(out.yaw == Approx(0.15));
  CHECK(out.sources == 1);                       // the nearer sample's
  CHECK(out.covariance(0, 0) == Approx(2.0));
  REQUIRE(h.at(18'000'000, out) == PoseLookup::found);
  CHECK(out.sources == 2);
  CHECK(h.at(20'000'001, out) == PoseLookup::not_yet);
  CHECK(h.at(9'999'999, out) == PoseLookup::too_old);
  REQUIRE(h.at(20'000'000, out) == PoseLookup::found);
  CHECK(out.position.x() == Approx(2.0));
  CHECK_FALSE(h.add(sample(15'000'000, 9.0, 0.0)));  // out of order: ignored
}

TEST_CASE("pose history: yaw interpolates the short way across +-pi", "[catalog][pose]") {
  PoseHistory h;
  const double pi = std::numbers::pi;
  REQUIRE(h.add(sample(0, 0.0, pi - 0.1)));
  REQUIRE(h.add(sample(100, 0.0, -pi + 0.1)));
  PoseSample out;
  REQUIRE(h.at(50, out) == PoseLookup::found);
  CHECK(std::abs(std::abs(out.yaw) - pi) < 1e-9);
  REQUIRE(h.at(25, out) == PoseLookup::found);
  CHECK(out.yaw == Approx(pi - 0.05));
}

TEST_CASE("pose history: keeps the newest kCapacity samples", "[catalog][pose]") {
  PoseHistory h;
  for (int i = 0; i < 100; ++i) REQUIRE(h.add(sample(i * 10, i, 0.0)));
  CHECK(h.size() == PoseHistory::kCapacity);
  CHECK(h.newest() == 990);
  PoseSample out;
  CHECK(h.at(10 * (100 - PoseHistory::kCapacity) - 1, out) == PoseLookup::too_old);
  REQUIRE(h.at(10 * (100 - PoseHistory::kCapacity) + 5, out) == PoseLookup::found);
  CHECK(out.position.x() == Approx(100 - PoseHistory::kCapacity + 0.5));
}
