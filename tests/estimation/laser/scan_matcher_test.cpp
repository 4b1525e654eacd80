#include "estimation/laser/scan_matcher.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "synthetic_world.hpp"

using namespace estimation::laser;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

LevelPoints level(const std::vector<float>& ranges) {
  const laser_test::UrgModel m;
  ScanView scan{0, ranges, m.angle_min, m.angle_increment};
  LevelPoints pts;
  to_level_points(scan, ScanGeometry{}, 0, 0, pts);
  return pts;
}

}  // namespace

TEST_CASE("pose algebra: compose, inverse and between are consistent") {
  const Pose2 a{1.0, 2.0, 30 * kDeg}, b{-0.5, 0.25, -50 * kDeg};
  const Pose2 ab = compose(a, b);
  const Pose2 back = between(a, ab);
  CHECK(back.x == Approx(b.x));
  CHECK(back.y == Approx(b.y));
  CHECK(back.yaw == Approx(b.yaw));
  const Pose2 id = compose(a, inverse(a));
  CHECK(id.x == Approx(0).margin(1e-12));
  CHECK(id.yaw == Approx(0).margin(1e-12));
}

TEST_CASE("matcher recovers a known motion between noise-free scans of a room to a tenth of a millimetre") {
  const auto world = laser_test::room();
  const Pose2 ref_pose{3.0, 1.5, 10 * kDeg};
  const Pose2 motion{0.12, -0.07, 4 * kDeg};  // current body in the reference body frame
  const Pose2 cur_pose = compose(ref_pose, motion);
  ScanMatcher matcher;
  matcher.set_reference(level(laser_test::scan(world, ref_pose.x, ref_pose.y, ref_pose.yaw)));
  const MatchResult m = matcher.match(level(laser_test::scan(world, cur_pose.x, cur_pose.y, cur_pose.yaw)), Pose2{});
  REQUIRE(m.converged);
  CHECK(m.motion.x == Approx(motion.x).margin(1e-4));
  CHECK(m.motion.y == Approx(motion.y).margin(1e-4));
  CHECK(m.motion.yaw == Approx(motion.yaw).margin(0.01 * kDeg));
  CHECK_FALSE(m.degenerate);
  CHECK(m.rms_residual < 0.005);
}

TEST_CASE("matcher on noisy scans stays within a centimetre and reports a matching covariance") {
  const auto world = laser_test::room();
  const Pose2 ref_pose{5.0, 3.0, -20 * kDeg};
  const Pose2 motion{-0.2, 0.1, -6 * kDeg};
  const Pose2 cur_pose = compose(ref_pose, motion);
  ScanMatcher matcher;
  matcher.set_reference(level(laser_test::scan(world, ref_pose.x, ref_pose.y, ref_pose.yaw, 0.01, 7)));
  const MatchResult m =
      matcher.match(level(laser_test::scan(world, cur_pose.x, cur_pose.y, cur_pose.yaw, 0.01, 8)), Pose2{});
  REQUIRE(m.converged);
  CHECK(std::hypot(m.motion.x - motion.x, m.motion.y - motion.y) < 0.01);
  CHECK(std::abs(m.motion.yaw - motion.yaw) < 0.3 * kDeg);
  // The reported standard deviations are of the right order: millimetres, not metres or microns.
  CHECK(std::sqrt(m.covariance(0, 0)) > 1e-4);
  CHECK(std::sqrt(m.covariance(0, 0)) < 0.01);
  // 1 cm of range noise, seen along the wall normals (times the cosine of the
  // incidence angle), plus the noise of lines fitted through 7 noisy points:
  // a few millimetres, and nothing like the 1e-4 m of noise-free scans.
  CHECK(m.rms_residual > 0.003);
  CHECK(m.rms_residual < 0.012);
}

TEST_CASE("matcher in a corridor says translation along it is unobservable and keeps the guess there") {
  const auto world = laser_test::corridor();
  const Pose2 motion{0.3, 0.05, 2 * kDeg};
  ScanMatcher matcher;
  matcher.set_reference(level(laser_test::scan(world, 0, 0, 0)));
  const Pose2 guess{0.1, 0.0, 0.0};
  const MatchResult m = matcher.match(level(laser_test::scan(world, motion.x, motion.y, motion.yaw)), guess);
  REQUIRE(m.converged);
  CHECK(m.degenerate);
  CHECK(std::abs(m.unobservable_direction.x()) > 0.99);  // along the corridor (x)
  CHECK(m.motion.y == Approx(motion.y).margin(2e-3));    // across it: measured
  CHECK(m.motion.yaw == Approx(motion.yaw).margin(0.05 * kDeg));
  CHECK(m.motion.x == Approx(guess.x).margin(0.02));     // along it: the guess, not a slide
  CHECK(m.covariance(0, 0) == Approx(100.0).epsilon(1e-6));                    // and the covariance says so
  CHECK(m.covariance(1, 1) < 1e-3);
}

TEST_CASE("matcher in a corridor with only a small box on a wall says the direction along it is not measured") {
  // The corridor plus a 12 cm deep box on one wall: the face towards the
  // scanner constrains the motion along the corridor with a dozen points,
  // where the walls give hundreds across it.
  auto world = laser_test::corridor();
  world.push_back({{1.5, -1.0}, {1.5, -0.88}});
  world.push_back({{1.5, -0.88}, {1.8, -0.88}});
  world.push_back({{1.8, -0.88}, {1.8, -1.0}});
  const Pose2 motion{0.05, 0.02, 0.5 * kDeg};
  const LevelPoints ref = level(laser_test::scan(world, 0, 0, 0));
  const LevelPoints cur = level(laser_test::scan(world, motion.x, motion.y, motion.yaw));
  MatcherConfig by_ratio_only;
  by_ratio_only.min_direction_information = 0.0;
  ScanMatcher ratio_only(by_ratio_only);
  ratio_only.set_reference(ref);
  const MatchResult r = ratio_only.match(cur, Pose2{});
  REQUIRE(r.converged);
  // The stub's points are enough for the ratio test...
  CHECK_FALSE(r.degenerate);
  CHECK(r.information_ratio > MatcherConfig{}.degeneracy_ratio);
  CHECK(r.weakest_information < MatcherConfig{}.min_direction_information);
  // ...but not for the default: the direction along the corridor is reported as not measured.
  ScanMatcher matcher;
  matcher.set_reference(ref);
  const MatchResult m = matcher.match(cur, Pose2{});
  REQUIRE(m.converged);
  CHECK(m.degenerate);
  CHECK(std::abs(m.unobservable_direction.x()) > 0.99);
  const Eigen::Vector2d u = m.unobservable_direction, across(-u.y(), u.x());
  CHECK(u.dot(m.covariance.topLeftCorner<2, 2>() * u) == Approx(100.0).epsilon(1e-6));
  CHECK(across.dot(m.covariance.topLeftCorner<2, 2>() * across) < 1e-3);
  CHECK(m.motion.y == Approx(motion.y).margin(2e-3));
}

TEST_CASE("matcher with no reference or an empty scan does not converge") {
  ScanMatcher matcher;
  LevelPoints empty;
  CHECK_FALSE(matcher.match(empty, Pose2{}).converged);
  matcher.set_reference(level(laser_test::scan(laser_test::room(), 3, 2, 0)));
  CHECK_FALSE(matcher.match(empty, Pose2{}).converged);
}
