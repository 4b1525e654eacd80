#include "estimation/laser/laser_odometer.hpp"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "hal/kit/angles.hpp"
#include "synthetic_world.hpp"

using namespace estimation::laser;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr TimeNs kScanPeriod = 100'000'000;  // 10 Hz

ScanView view(const std::vector<float>& r, TimeNs t) {
  const laser_test::UrgModel m;
  return ScanView{t, r, m.angle_min, m.angle_increment};
}

// A path through the room: an arc at about 0.3 m/s, turning 1.5 degrees a scan.
Pose2 path(int k) {
  const double s = 0.03 * k;
  return Pose2{2.8 + 1.2 * std::sin(s / 1.2), 1.4 + 1.2 * (1 - std::cos(s / 1.2)), 0.2 + 1.5 * kDeg * k};
}

}  // namespace

TEST_CASE("laser odometry follows a 3 m path through the room with centimetre drift on noisy scans") {
  const auto world = laser_test::room();
  LaserOdometer odo;
  const Pose2 start = path(0);
  odo.reset(Pose2{0, 0, 0});
  LaserOdometryResult r;
  int keyframes = 0;
  for (int k = 0; k <= 100; ++k) {
    const Pose2 p = path(k);
    const auto ranges = laser_test::scan(world, p.x, p.y, p.yaw, 0.01, 100 + static_cast<unsigned>(k));
    r = odo.process(view(ranges, k * kScanPeriod), 0, 0);
    INFO("scan " << k << ": " << to_string(r.reason) << ", overlap " << r.overlap << ", rms " << r.rms_residual);
    REQUIRE(r.valid);
    if (r.new_keyframe) ++keyframes;
  }
  const Pose2 truth = between(start, path(100));  // odometry frame = the first body frame
  CHECK(std::hypot(r.pose.x - truth.x, r.pose.y - truth.y) < 0.03);
  CHECK(std::abs(hal::kit::angle_difference(r.pose.yaw, truth.yaw)) < 0.5 * kDeg);
  CHECK(keyframes > 3);     // keyframes were renewed along the way
  CHECK(keyframes < 60);    // but not on every scan
  CHECK(std::sqrt(r.covariance(0, 0)) > 1e-4);  // uncertainty grew with distance
}

TEST_CASE("laser odometry reports an unplugged scanner and resumes from the predicted pose") {
  const auto world = laser_test::room();
  LaserOdometer odo;
  std::vector<float> dead(769, 0.0f);
  CHECK(odo.process(view(dead, 0), 0, 0).reason == LaserReason::too_few_points);
  for (int k = 0; k < 5; ++k) {
    const Pose2 p = path(k);
    REQUIRE(odo.process(view(laser_test::scan(world, p.x, p.y, p.yaw), k * kScanPeriod), 0, 0).valid);
  }
  const LaserOdometryResult gone = odo.process(view(dead, 5 * kScanPeriod), 0, 0);
  CHECK_FALSE(gone.valid);
  CHECK(gone.reason == LaserReason::too_few_points);
  const Pose2 p6 = path(6);
  const LaserOdometryResult back = odo.process(view(laser_test::scan(world, p6.x, p6.y, p6.yaw), 6 * kScanPeriod), 0, 0);
  CHECK(back.valid);
  const Pose2 truth = between(path(0), p6);
  CHECK(std::hypot(back.pose.x - truth.x, back.pose.y - truth.y) < 0.01);
}

TEST_CASE("laser odometry refuses a scan from somewhere else instead of jumping") {
  const auto world = laser_test::room();
  LaserOdometer odo;
  for (int k = 0; k < 4; ++k) {
    const Pose2 p = path(k);
    REQUIRE(odo.process(view(laser_test::scan(world, p.x, p.y, p.yaw), k * kScanPeriod), 0, 0).valid);
  }
  const Pose2 before = odo.process(view(laser_test::scan(world, path(4).x, path(4).y, path(4).yaw), 4 * kScanPeriod), 0, 0).pose;
  // A scan taken 3 m away and turned 90 degrees (a wrong scan, or a kidnap).
  const LaserOdometryResult r = odo.process(view(laser_test::scan(world, 6.5, 3.5, 1.8), 5 * kScanPeriod), 0, 0);
  CHECK_FALSE(r.valid);
  CHECK(r.reason != LaserReason::ok);
  CHECK(std::hypot(r.pose.x - before.x, r.pose.y - before.y) < 0.1);  // the prediction, not the far pose
}

TEST_CASE("laser odometry measures the increment after a refused scan from that scan, and after an empty scan from the last valid one") {
  const auto world = laser_test::room();
  LaserOdometer odo;
  for (int k = 0; k <= 4; ++k) {
    const Pose2 p = path(k);
    const LaserOdometryResult r = odo.process(view(laser_test::scan(world, p.x, p.y, p.yaw), k * kScanPeriod), 0, 0);
    REQUIRE(r.valid);
  }
  // A scan from somewhere else is refused and becomes the keyframe; the next
  // scan on the path does not match it and becomes the keyframe in its turn.
  const LaserOdometryResult foreign = odo.process(view(laser_test::scan(world, 6.5, 3.5, 1.8), 5 * kScanPeriod), 0, 0);
  CHECK_FALSE(foreign.valid);
  const Pose2 p6 = path(6), p7 = path(7);
  const LaserOdometryResult again = odo.process(view(laser_test::scan(world, p6.x, p6.y, p6.yaw), 6 * kScanPeriod), 0, 0);
  CHECK_FALSE(again.valid);
  // The first valid increment is the motion from scan 6, not from scan 4 (the
  // last valid one): scan 6's points are what it was matched against.
  const LaserOdometryResult back = odo.process(view(laser_test::scan(world, p7.x, p7.y, p7.yaw), 7 * kScanPeriod), 0, 0);
  REQUIRE(back.valid);
  const Pose2 truth = between(p6, p7);
  CHECK(std::hypot(back.increment.x - truth.x, back.increment.y - truth.y) < 0.005);
  CHECK(std::abs(back.increment.yaw - truth.yaw) < 0.2 * kDeg);
  const Pose2 from_last_valid = between(path(4), p7);
  CHECK(std::hypot(back.increment.x - from_last_valid.x, back.increment.y - from_last_valid.y) > 0.05);

  // A scan with no returns leaves the chain at the last valid scan: the next
  // increment spans both periods.
  std::vector<float> dead(769, 0.0f);
  const LaserOdometryResult gone = odo.process(view(dead, 8 * kScanPeriod), 0, 0);
  CHECK_FALSE(gone.valid);
  const Pose2 p9 = path(9);
  const LaserOdometryResult after = odo.process(view(laser_test::scan(world, p9.x, p9.y, p9.yaw), 9 * kScanPeriod), 0, 0);
  REQUIRE(after.valid);
  const Pose2 span = between(p7, p9);
  CHECK(std::hypot(after.increment.x - span.x, after.increment.y - span.y) < 0.005);
}

TEST_CASE("laser odometry in a corridor flags the direction it cannot see, in the odometry frame") {
  const auto world = laser_test::corridor();
  LaserOdometer odo;
  // Body turned 90 degrees: the corridor runs along the odometry frame's... body y axis.
  LaserOdometryResult r;
  for (int k = 0; k < 5; ++k) r = odo.process(view(laser_test::scan(world, 0.03 * k, 0, 0.5 * kDeg * k), k * kScanPeriod), 0, 0);
  REQUIRE(r.valid);
  CHECK(r.degenerate);
  CHECK(std::abs(r.unobservable_direction.x()) > 0.99);
  CHECK(r.covariance(0, 0) > 10.0);
  CHECK(r.covariance(1, 1) < 0.01);
}

TEST_CASE("laser odometry refuses increments faster than the vehicle flies") {
  // 0.15 m a scan (1.5 m/s) straight through the room under a 1 m/s limit:
  // each match is within max_jump_m of a prediction that follows it, so only
  // the speed says it is wrong (in the hold's web frames every 0.85 m such a
  // prediction held itself one frame on per scan while the vehicle hovered).
  const auto world = laser_test::room();
  auto fly = [&](double max_speed) {
    LaserOdometerConfig c;
    c.max_speed = max_speed;
    LaserOdometer odo(c);
    int refused_for_speed = 0, valid = 0;
    for (int k = 0; k < 8; ++k) {
      const LaserOdometryResult r =
          odo.process(view(laser_test::scan(world, 1.0 + 0.15 * k, 2.5, 0.0), k * kScanPeriod), 0, 0);
      UNSCOPED_INFO("limit " << max_speed << " scan " << k << ": " << to_string(r.reason));
      if (k > 0 && r.valid) ++valid;
      if (r.reason == LaserReason::jump) ++refused_for_speed;
    }
    return std::pair<int, int>{valid, refused_for_speed};
  };
  const auto [valid_slow_limit, jumps] = fly(1.0);
  CHECK(valid_slow_limit == 0);
  CHECK(jumps >= 6);  // one may fail to converge instead
  const auto [valid_fast_limit, no_jumps] = fly(3.0);  // the same scans under a limit they keep to
  CHECK(valid_fast_limit == 7);
  CHECK(no_jumps == 0);
  const auto [valid_unbounded, none] = fly(0.0);  // off, the default
  CHECK(valid_unbounded == 7);
  CHECK(none == 0);
  CHECK(LaserOdometerConfig{}.max_speed == 0.0);
}

TEST_CASE("laser reasons have names") {
  CHECK(std::string(to_string(LaserReason::too_few_points)) == "too few valid ranges");
  CHECK(std::string(to_string(LaserReason::jump)) == "match far from the motion prediction");
}
