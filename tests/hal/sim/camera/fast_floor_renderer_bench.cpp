// The ground camera's rendering cost per 752x480 frame: the fast renderer
// (the simulation loop's) at a few heights and tilts, with and without the
// datasets' sensor effects, and the exact renderer (the datasets') for
// comparison. Floor: the datasets' layout, a 1024 mirror-tiled texture at
// 2.5 mm per texel (the synthetic one, so no file is needed).
//
//   fast_floor_renderer_bench [--baseline] [google benchmark flags]
//   fast_floor_renderer_bench --frames N [--exact] [--baseline]
//        N frames along a short path, no timing (for callgrind's instruction
//        count), and a hash of every byte of them (the same bytes on both paths)
// --baseline: the fast renderer's loops for the build's baseline instruction
// set, not the AVX2 ones it picks on a CPU that has AVX2.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/sim/sim_description.hpp"
#include "hal/sim/camera/fast_floor_renderer.hpp"
#include "hal/sim/camera/sequence.hpp"

using namespace hal::sim::camera;

namespace {

bool g_baseline = false;  // --baseline

std::shared_ptr<const FloorTexture> texture() {
  static const auto t = std::make_shared<const FloorTexture>(mirror_tile(make_synthetic_texture(512, 5)), 0.0025);
  return t;
}

// Camera pose: down from `height`, rolled by `tilt`, heading `yaw`.
Eigen::Isometry3d pose(double x, double y, double height, double tilt, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d down;
  down << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * down *
               Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, height);
  return T;
}

SensorEffects dataset_effects(std::uint64_t seed) {
  SensorEffects fx;
  fx.gain = 1.04;
  fx.vignetting = 0.25;
  fx.noise_sigma = 2.0;
  fx.noise_seed = seed;
  return fx;
}

// Args: height in cm, tilt in mrad, effects on (1) or off (0).
void BM_FastFloorRender(benchmark::State& state) {
  FastFloorRenderer r(scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0), texture());
  if (g_baseline) r.use_baseline();
  const int w = r.camera().width, h = r.camera().height;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(w * h));
  const double height = static_cast<double>(state.range(0)) / 100.0;
  const double tilt = static_cast<double>(state.range(1)) / 1000.0;
  const bool effects = state.range(2) != 0;
  std::uint64_t k = 0;
  for (auto _ : state) {
    // A slowly moving pose, so the texture is not the same cache lines every frame.
    const double s = 0.01 * static_cast<double>(k % 200);
    const SensorEffects fx = effects ? dataset_effects(k) : SensorEffects{};
    r.render(pose(s, 0.5 * s, height, tilt, 0.3 + s), fx, {buf.data(), buf.size()}, static_cast<std::size_t>(w));
    benchmark::DoNotOptimize(buf.data());
    benchmark::ClobberMemory();
    ++k;
  }
  state.counters["no_floor_px"] = static_cast<double>(r.stats().no_floor_pixels);
}
BENCHMARK(BM_FastFloorRender)
    ->ArgNames({"height_cm", "tilt_mrad", "effects"})
    ->Args({150, 0, 1})
    ->Args({150, 0, 0})
    ->Args({50, 0, 1})
    ->Args({300, 0, 1})
    ->Args({150, 200, 1})
    ->Args({150, 500, 1})
    ->Unit(benchmark::kMillisecond);

void BM_ExactFloorRender(benchmark::State& state) {
  const FloorRenderer r(scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0), texture());
  cv::Mat img;
  const double height = static_cast<double>(state.range(0)) / 100.0;
  std::uint64_t k = 0;
  for (auto _ : state) {
    const double s = 0.01 * static_cast<double>(k % 200);
    r.render({pose(s, 0.5 * s, height, 0.0, 0.3 + s)}, dataset_effects(k), img);
    benchmark::DoNotOptimize(img.data);
    ++k;
  }
}
BENCHMARK(BM_ExactFloorRender)->ArgNames({"height_cm"})->Arg(150)->Unit(benchmark::kMillisecond);

// --frames N: N frames at 1.5 m with the datasets' effects, no timing.
int run_frames(int n, bool exact) {
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(c.width * c.height));
  FastFloorRenderer fast(c, texture());
  if (g_baseline) fast.use_baseline();
  const FloorRenderer slow(c, texture());
  cv::Mat img;
  unsigned sum = 0;
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a over every byte of every fast frame
  for (int k = 0; k < n; ++k) {
    const double s = 0.01 * k;
    const auto T = pose(s, 0.5 * s, 1.5, 0.0, 0.3 + s);
    if (exact) {
      slow.render({T}, dataset_effects(static_cast<std::uint64_t>(k)), img);
      sum += img.at<std::uint8_t>(240, 376);
    } else {
      fast.render(T, dataset_effects(static_cast<std::uint64_t>(k)), {buf.data(), buf.size()},
                  static_cast<std::size_t>(c.width));
      sum += buf[240 * 752 + 376];
      for (const std::uint8_t b : buf) hash = (hash ^ b) * 1099511628211ULL;
    }
  }
  std::printf("%d frames (%s%s), checksum %u, hash of every byte %016llx\n", n, exact ? "exact" : "fast",
              exact ? "" : (fast.uses_avx2() ? ", AVX2 loops" : ", baseline loops"), sum,
              static_cast<unsigned long long>(hash));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // --baseline is ours: taken out before Google Benchmark sees the arguments.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--baseline") == 0) {
      g_baseline = true;
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      bool exact = false;
      for (int j = 1; j < argc; ++j) exact = exact || std::strcmp(argv[j], "--exact") == 0;
      return run_frames(std::stoi(argv[i + 1]), exact);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
