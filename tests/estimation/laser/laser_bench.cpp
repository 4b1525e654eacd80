// Cost of the laser estimators per URG scan (769 steps, 682 valid).
#include <benchmark/benchmark.h>

#include "estimation/laser/laser_odometer.hpp"
#include "estimation/laser/mirror_height.hpp"
#include "synthetic_world.hpp"

namespace {

using namespace estimation::laser;

void BM_LaserOdometerScan(benchmark::State& state) {
  const auto world = laser_test::room();
  std::vector<std::vector<float>> scans;
  for (int k = 0; k < 64; ++k) scans.push_back(laser_test::scan(world, 2.5 + 0.03 * k, 1.5 + 0.01 * k, 0.02 * k, 0.01, static_cast<unsigned>(k)));
  const laser_test::UrgModel m;
  LaserOdometer odo;
  std::int64_t k = 0;
  for (auto _ : state) {
    const auto& r = scans[static_cast<std::size_t>(k % 64)];
    if (k % 64 == 0) odo.reset();
    benchmark::DoNotOptimize(odo.process(ScanView{k * 100'000'000LL, r, m.angle_min, m.angle_increment}, 0, 0));
    ++k;
  }
}
BENCHMARK(BM_LaserOdometerScan)->Unit(benchmark::kMicrosecond);

void BM_MirrorHeightScan(benchmark::State& state) {
  MirrorHeightConfig c;
  c.sector[0] = MirrorSector{0, 40, Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 0, -1), 0};
  c.sector[1] = MirrorSector{728, 768, Eigen::Vector3d(-0.1, 0, 0), Eigen::Vector3d(0, 0, -1), 0};
  std::vector<float> r(769, 1.2f);
  MirrorHeightEstimator est(c);
  std::int64_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(est.process(ScanView{++k * 100'000'000LL, r, 0, 0}, 0.01, 0.02));
}
BENCHMARK(BM_MirrorHeightScan)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
