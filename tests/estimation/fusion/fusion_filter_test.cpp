#include "estimation/fusion/fusion_filter.hpp"

#include <catch2/catch.hpp>
#include <cmath>

using namespace estimation::fusion;
using Approx = Catch::Detail::Approx;

namespace {
constexpr TimeNs kMs = 1'000'000;
constexpr double kG = 9.81;
constexpr double kPi = 3.14159265358979323846;

FusionFilter started(const Eigen::Vector3d& p = Eigen::Vector3d::Zero(), double yaw = 0.0) {
  FusionFilter f;
  f.initialise(0, p, yaw, FilterInitial{});
  return f;
}
}  // namespace

TEST_CASE("prediction with a constant specific force follows the constant acceleration exactly", "[fusion][filter]") {
  FusionFilter f = started();
  ImuInput imu;
  imu.accel = Eigen::Vector3d(0.5, -0.2, kG + 0.1);  // level: a = (0.5, -0.2, 0.1)
  for (int k = 1; k <= 100; ++k) {
    imu.t = (k - 1) * 10 * kMs;
    f.predict(k * 10 * kMs, &imu, 0.0, 0.0);
  }
  const double t = 1.0;
  CHECK(f.position().x() == Approx(0.5 * 0.5 * t * t).margin(1e-9));
  CHECK(f.position().y() == Approx(0.5 * -0.2 * t * t).margin(1e-9));
  CHECK(f.position().z() == Approx(0.5 * 0.1 * t * t).margin(1e-9));
  CHECK(f.velocity().x() == Approx(0.5).margin(1e-9));
}

TEST_CASE("nose-down pitch turns thrust into forward acceleration along the heading", "[fusion][filter]") {
  const double pitch = 0.1, yaw = kPi / 2.0;  // heading along +y of W
  FusionFilter f = started(Eigen::Vector3d::Zero(), yaw);
  ImuInput imu;
  imu.accel = Eigen::Vector3d(0, 0, kG / std::cos(pitch));  // hover thrust tilted forward
  f.predict(1'000'000'000, &imu, 0.0, pitch);
  CHECK(f.velocity().y() == Approx(kG * std::tan(pitch)).epsilon(1e-9));
  CHECK(f.velocity().x() == Approx(0.0).margin(1e-9));
  CHECK(f.velocity().z() == Approx(0.0).margin(1e-9));
}

TEST_CASE("heading follows the yaw rate of a banked turn", "[fusion][filter]") {
  FusionFilter f = started();
  ImuInput imu;
  const double roll = 0.2, rate = 0.3;
  // A level-heading turn at rate r seen in the rolled body: q = sin(roll) r, z = cos(roll) r.
  imu.gyro = Eigen::Vector3d(0, std::sin(roll) * rate, std::cos(roll) * rate);
  imu.accel = Eigen::Vector3d(0, 0, kG);
  f.predict(1'000'000'000, &imu, roll, 0.0);
  CHECK(f.yaw() == Approx(rate).epsilon(1e-9));
}

TEST_CASE("an exact odometry increment has no innovation and a wrong one is refused", "[fusion][filter]") {
  // Clone at (0.5, 1.5, yaw 0.1); then one second at (0.5, 0.5) m/s puts the
  // body at (1.0, 2.0): the increment in the clone's level frame is Rz(-0.1) (0.5, 0.5).
  FusionFilter f;
  f.initialise(0, Eigen::Vector3d(0.5, 1.5, 1.0), 0.1, FilterInitial{}, Eigen::Vector3d(0.5, 0.5, 0.0));
  f.take_clone(0);
  f.predict(1'000'000'000, nullptr, 0.0, 0.0);
  REQUIRE(f.position().x() == Approx(1.0));
  OdometryInput inc;
  inc.valid = true;
  inc.dx = std::cos(0.1) * 0.5 + std::sin(0.1) * 0.5;
  inc.dy = -std::sin(0.1) * 0.5 + std::cos(0.1) * 0.5;
  inc.covariance = Eigen::Matrix3d::Identity() * 1e-6;
  CHECK(f.update_increment(0, inc, 16.27, false).nis == Approx(0.0).margin(1e-9));
  OdometryInput wrong = inc;
  wrong.dx += 10.0;  // far beyond what a second of constant velocity allows
  const UpdateResult r = f.update_increment(0, wrong, 16.27, true);
  CHECK_FALSE(r.passed);
  CHECK_FALSE(r.applied);
  CHECK(f.position().x() == Approx(1.0));
}

TEST_CASE("reset_position moves the clones with the position", "[fusion][filter]") {
  FusionFilter f = started(Eigen::Vector3d(1, 1, 1), 0.0);
  f.take_clone(0);
  f.reset_position(Eigen::Vector3d(3, 0, 1), 0.01);
  CHECK(f.position() == Eigen::Vector3d(3, 0, 1));
  CHECK(f.state()(FusionFilter::kClone0) == Approx(3.0));
  CHECK(f.state()(FusionFilter::kClone0 + 1) == Approx(0.0));
  CHECK(std::sqrt(f.covariance()(0, 0)) == Approx(0.01));
}

TEST_CASE("an increment pulls the position along the motion it measures", "[fusion][filter]") {
  FusionFilter f = started(Eigen::Vector3d(0, 0, 1), 0.5);
  f.take_clone(0);
  // The filter believes it stood still for a second (large uncertainty).
  f.predict(1'000'000'000, nullptr, 0.0, 0.0);
  OdometryInput inc;
  inc.valid = true;
  inc.dx = 0.3;  // 0.3 m forward along a heading of 0.5 rad
  inc.covariance = Eigen::Matrix3d::Identity() * 1e-6;
  const UpdateResult r = f.update_increment(0, inc, 1e9, true);
  REQUIRE(r.applied);
  CHECK(f.position().x() == Approx(0.3 * std::cos(0.5)).margin(2e-3));
  CHECK(f.position().y() == Approx(0.3 * std::sin(0.5)).margin(2e-3));
  CHECK(r.position_change.head<2>().norm() == Approx(0.3).margin(2e-3));
}

TEST_CASE("an increment that leaves a direction unmeasured moves the position only across it", "[fusion][filter]") {
  // The laser along a featureless wall: the matcher reports 100 m^2 along
  // the wall (the body's x here) and keeps its guess there; whatever the
  // increment says along it must not move the estimate.
  FusionFilter f = started(Eigen::Vector3d(0, 0, 1), 0.5);
  f.take_clone(0);
  f.predict(1'000'000'000, nullptr, 0.0, 0.0);
  OdometryInput inc;
  inc.valid = true;
  inc.dx = 0.4;  // along the wall: not measured
  inc.dy = 0.1;  // across it: measured
  inc.covariance = Eigen::Vector3d(100.0, 1e-6, 1e-6).asDiagonal();
  const Eigen::Vector2d along(std::cos(0.5), std::sin(0.5)), across(-std::sin(0.5), std::cos(0.5));
  const Eigen::Matrix2d P0 = f.covariance().block<2, 2>(FusionFilter::kP, FusionFilter::kP);
  const UpdateResult r = f.update_increment(0, inc, 16.27, true);
  REQUIRE(r.applied);
  CHECK(std::abs(along.dot(f.position().head<2>())) < 1e-9);
  CHECK(across.dot(f.position().head<2>()) == Approx(0.1).margin(2e-3));
  // Nothing learnt along the wall, the position across it pinned down.
  const Eigen::Matrix2d P1 = f.covariance().block<2, 2>(FusionFilter::kP, FusionFilter::kP);
  CHECK(along.dot(P1 * along) == Approx(along.dot(P0 * along)).epsilon(1e-6));
  CHECK(across.dot(P1 * across) < 0.01 * across.dot(P0 * across));
}

TEST_CASE("take_clone copies the pose and its covariance into the clone", "[fusion][filter]") {
  FusionFilter f = started(Eigen::Vector3d(1, 2, 3), 0.4);
  f.predict(500'000'000, nullptr, 0.0, 0.0);
  f.take_clone(1);
  const int c = FusionFilter::kClone0 + 3;
  CHECK(f.state()(c) == 1.0);
  CHECK(f.state()(c + 1) == 2.0);
  CHECK(f.state()(c + 2) == Approx(0.4));
  const auto& P = f.covariance();
  CHECK(P(c, c) == P(FusionFilter::kP, FusionFilter::kP));
  CHECK(P(c + 2, c + 2) == P(FusionFilter::kYaw, FusionFilter::kYaw));
  CHECK(P(c, FusionFilter::kV) == P(FusionFilter::kP, FusionFilter::kV));
  CHECK(P(c, FusionFilter::kP) == P(FusionFilter::kP, FusionFilter::kP));
}

TEST_CASE("a position fix far outside the gate leaves the state untouched", "[fusion][filter]") {
  FusionFilter f = started(Eigen::Vector3d(1, 1, 1));
  const UpdateResult r = f.update_position(Eigen::Vector3d(5, 1, 1), 0.01, 16.27, true);
  CHECK_FALSE(r.passed);
  CHECK(r.nis > 1000.0);
  CHECK(f.position() == Eigen::Vector3d(1, 1, 1));
  const UpdateResult ok = f.update_position(Eigen::Vector3d(1.02, 1, 1), 0.01, 16.27, true);
  CHECK(ok.applied);
  CHECK(f.position().x() > 1.01);
}

TEST_CASE("the baro corrects its own offset, not the height, once the height is known", "[fusion][filter]") {
  FusionFilter f = started(Eigen::Vector3d(0, 0, 1.0));  // height known to 5 cm, offset unknown (5 m)
  for (int i = 0; i < 20; ++i) f.update_baro(101.0, 0.1, 1e9, true);
  CHECK(f.position().z() == Approx(1.0).margin(0.02));
  CHECK(f.state()(FusionFilter::kBaro) == Approx(100.0).margin(0.05));
}
