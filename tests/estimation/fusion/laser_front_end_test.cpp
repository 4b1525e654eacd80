#include "estimation/fusion/laser_front_end.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "tests/estimation/laser/synthetic_world.hpp"

using namespace estimation::fusion;

namespace {

constexpr TimeNs kScanPeriod = 100'000'000;  // 10 Hz

ScanInput input(const std::vector<float>& ranges, TimeNs t) {
  const laser_test::UrgModel m;
  ScanInput in;
  in.t = t;
  in.count = static_cast<int>(ranges.size());
  in.angle_min = m.angle_min;
  in.angle_increment = m.angle_increment;
  for (std::size_t i = 0; i < ranges.size(); ++i) in.ranges[i] = ranges[i];
  return in;
}

FusionConfig laser_only() {
  FusionConfig c;
  c.mirror_heights = false;
  return c;
}

}  // namespace

TEST_CASE("laser front end starts each increment at the scan the odometer matched it against, a refused one included") {
  const auto world = laser_test::room();
  LaserFrontEnd front(laser_only());
  // Straight along x at 0.3 m/s, 3 cm a scan.
  auto at = [&](int k) { return input(laser_test::scan(world, 2.5 + 0.03 * k, 1.5, 0.1), k * kScanPeriod); };
  OdometryInput o = front.process(at(0), 0, 0).odometry;
  CHECK(o.restart);
  CHECK(o.chain_start);
  for (int k = 1; k <= 3; ++k) {
    o = front.process(at(k), 0, 0).odometry;
    REQUIRE(o.valid);
    CHECK(o.t_prev == (k - 1) * kScanPeriod);
    CHECK(o.chain_start);
  }
  // Scan 4 from elsewhere is refused; scan 5 does not match it and is refused
  // too. Each becomes the odometer's keyframe: a chain start (the fusion
  // clones there), not a measurement.
  o = front.process(input(laser_test::scan(world, 6.5, 3.5, 1.8), 4 * kScanPeriod), 0, 0).odometry;
  CHECK_FALSE(o.valid);
  CHECK_FALSE(o.restart);
  CHECK(o.chain_start);
  o = front.process(at(5), 0, 0).odometry;
  CHECK_FALSE(o.valid);
  CHECK(o.chain_start);
  // Scan 6 is matched against scan 5: its increment starts there, 3 cm.
  o = front.process(at(6), 0, 0).odometry;
  REQUIRE(o.valid);
  CHECK(o.t_prev == 5 * kScanPeriod);
  CHECK(std::hypot(o.dx - 0.03, o.dy) < 0.005);
  o = front.process(at(7), 0, 0).odometry;
  REQUIRE(o.valid);
  CHECK(o.t_prev == 6 * kScanPeriod);
  CHECK(std::hypot(o.dx - 0.03, o.dy) < 0.005);
  // A scan with no returns is no refusal: the increment after it spans both periods.
  o = front.process(input(std::vector<float>(769, 0.0f), 8 * kScanPeriod), 0, 0).odometry;
  CHECK_FALSE(o.valid);
  CHECK_FALSE(o.chain_start);
  o = front.process(at(9), 0, 0).odometry;
  REQUIRE(o.valid);
  CHECK(o.t_prev == 7 * kScanPeriod);
  CHECK(std::hypot(o.dx - 0.06, o.dy) < 0.01);
  // Every scan's reason is counted: the first, the two refused, the empty one.
  CHECK(front.scans_with(estimation::laser::LaserReason::first_scan) == 1);
  CHECK(front.scans_with(estimation::laser::LaserReason::too_few_points) == 1);
  CHECK(front.scans_with(estimation::laser::LaserReason::ok) == 6);
  std::uint64_t refused = 0;
  for (auto r : {estimation::laser::LaserReason::no_overlap, estimation::laser::LaserReason::not_converged,
                 estimation::laser::LaserReason::bad_residual, estimation::laser::LaserReason::jump})
    refused += front.scans_with(r);
  CHECK(refused == 2);
}
