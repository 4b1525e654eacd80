// Speed of the ground-plane odometer at 752x480 (image already in memory).
//
//   bench_vo                          Google Benchmark: default vs paper_plain
//   bench_vo --frames N [--paper]     just run N frames (for valgrind --tool=callgrind
//                                     --toggle-collect='*GroundPlaneOdometer::process*')
//
// Frames are rendered once before timing: a real floor photograph
// (python3-skimage's gravel.png, when installed) or a procedural texture,
// seen by a distorted 752x480 camera along a smooth flight.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "estimation/vo/ground_plane_odometer.hpp"
#include "tests/estimation/vo/odometer_sequence.hpp"

using namespace estimation::vo;
using namespace estimation::vo::testing;

namespace {

struct Sequence {
  CameraModel cam = full_camera();
  Eigen::Isometry3d T_BS = downward_T_BS();
  std::vector<SequenceFrame> truth;
  std::vector<cv::Mat> images;
  std::string texture_name;
};

int g_frames = 200;

const Sequence& sequence() {
  static const Sequence s = [] {
    Sequence q;
    cv::Mat tex = cv::imread("/usr/lib/python3/dist-packages/skimage/data/gravel.png", cv::IMREAD_GRAYSCALE);
    double res = 0.002;
    q.texture_name = "skimage gravel.png";
    if (tex.empty()) {
      tex = procedural_texture(1024, 5);
      q.texture_name = "procedural";
    }
    FloorRenderer r(q.cam, q.T_BS, tex, res);
    q.truth = smooth_flight(g_frames, 20.0, 0.3);
    for (const auto& f : q.truth) {
      cv::Mat img;
      r.render(f.truth, img);
      q.images.push_back(img);
    }
    return q;
  }();
  return s;
}

FrameInput input(const Sequence& s, std::size_t k) {
  FrameInput in;
  in.t = s.truth[k].t;
  in.image = s.images[k];
  in.roll = s.truth[k].truth.roll;
  in.pitch = s.truth[k].truth.pitch;
  in.height = s.truth[k].truth.height;
  in.gyro_rate = s.truth[k].gyro_rate;
  return in;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

void run_odometer(benchmark::State& state, const OdometerConfig& cfg) {
  const Sequence& s = sequence();
  GroundPlaneOdometer odo(s.cam, s.T_BS, cfg);
  std::vector<double> total_us, track_us, detect_us, outlier_us;
  std::size_t k = 0;
  int valid = 0, inliers = 0;
  for (auto _ : state) {
    if (k == s.images.size()) {
      state.PauseTiming();
      odo.reset();
      k = 0;
      state.ResumeTiming();
    }
    const auto t0 = std::chrono::steady_clock::now();
    const OdometerOutput o = odo.process(input(s, k));
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(o.x);
    if (k > 0) {  // the first frame of a run only detects
      total_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      track_us.push_back(static_cast<double>(o.timings_ns.track) * 1e-3);
      detect_us.push_back(static_cast<double>(o.timings_ns.detect) * 1e-3);
      outlier_us.push_back(static_cast<double>(o.timings_ns.outliers) * 1e-3);
      valid += o.valid ? 1 : 0;
      inliers += o.quality.inliers;
    }
    ++k;
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, total_us.size()));
  state.counters["median_us"] = percentile(total_us, 0.5);
  state.counters["p90_us"] = percentile(total_us, 0.9);
  state.counters["track_med_us"] = percentile(track_us, 0.5);
  state.counters["detect_med_us"] = percentile(detect_us, 0.5);
  state.counters["msac_med_us"] = percentile(outlier_us, 0.5);
  state.counters["valid_frac"] = static_cast<double>(valid) / n;
  state.counters["inliers"] = static_cast<double>(inliers) / n;
  state.SetLabel(s.texture_name);
}

void BM_OdometerDefault(benchmark::State& state) { run_odometer(state, OdometerConfig::defaults()); }
void BM_OdometerPaperPlain(benchmark::State& state) { run_odometer(state, OdometerConfig::paper_plain()); }
BENCHMARK(BM_OdometerDefault)->Unit(benchmark::kMicrosecond)->MinTime(3.0);
BENCHMARK(BM_OdometerPaperPlain)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--frames") == 0) {
    const int frames = std::atoi(argv[2]);
    g_frames = std::max(2, std::min(frames, 200));
    const bool paper = argc >= 4 && std::strcmp(argv[3], "--paper") == 0;
    const Sequence& s = sequence();
    GroundPlaneOdometer odo(s.cam, s.T_BS, paper ? OdometerConfig::paper_plain() : OdometerConfig::defaults());
    int valid = 0;
    for (int i = 0; i < frames; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) % s.images.size();
      if (k == 0 && i > 0) odo.reset();
      valid += odo.process(input(s, k)).valid ? 1 : 0;
    }
    std::printf("%s: %d frames, %d valid\n", paper ? "paper_plain" : "default", frames, valid);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
