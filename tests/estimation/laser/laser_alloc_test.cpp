// The laser estimators run inside the estimation loop: after construction,
// processing a scan must not allocate. The global allocation functions of
// this program count every call.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "estimation/laser/laser_odometer.hpp"
#include "estimation/laser/mirror_height.hpp"
#include "synthetic_world.hpp"

// The replacement allocation functions forward to malloc and free by design;
// under -fsanitize GCC cannot see that and warns about a mismatch.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
  const long before = g_allocations.load();
  int valid = 0;
  for (int k = 0; k < 30; ++k) {
    const ScanView v{k * 100'000'000LL, scans[static_cast<std::size_t>(k)], m.angle_min, m.angle_increment};
    valid += odo->process(v, 0.01, -0.02).valid ? 1 : 0;
    heights->process(v, 0.01, -0.02);
  }
  CHECK(g_allocations.load() == before);
  CHECK(valid == 30);
}
