// The laser estimators run inside the estimation loop: after construction,
// processing a scan must not allocate. The global allocation functions of
// this program count every call (tests/support/allocation_counter.hpp).
#include <catch2/catch.hpp>

#include "estimation/laser/laser_odometer.hpp"
#include "estimation/laser/mirror_height.hpp"
#include "synthetic_world.hpp"
#include "tests/support/allocation_counter.hpp"

TEST_CASE("laser odometry and mirror heights allocate nothing per scan") {
  using namespace estimation::laser;
  const auto world = laser_test::room();
  std::vector<std::vector<float>> scans;
  for (int k = 0; k < 30; ++k) scans.push_back(laser_test::scan(world, 2.5 + 0.04 * k, 1.5, 0.02 * k, 0.01, static_cast<unsigned>(k)));
  const laser_test::UrgModel m;
  auto odo = std::make_unique<LaserOdometer>();
  MirrorHeightConfig hc;
  hc.sector[0] = MirrorSector{0, 40, Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0, -1), 0};
  hc.sector[1] = MirrorSector{728, 768, Eigen::Vector3d(-0.1, 0, 0), Eigen::Vector3d(0, 0, -1), 0};
  auto heights = std::make_unique<MirrorHeightEstimator>(hc);
  const test_support::AllocationCounter allocations;
  int valid = 0;
  for (int k = 0; k < 30; ++k) {
    const ScanView v{k * 100'000'000LL, scans[static_cast<std::size_t>(k)], m.angle_min, m.angle_increment};
    valid += odo->process(v, 0.01, -0.02).valid ? 1 : 0;
    heights->process(v, 0.01, -0.02);
  }
  const std::size_t allocated = allocations.count();
  CHECK(allocated == 0);
  CHECK(valid == 30);
}
