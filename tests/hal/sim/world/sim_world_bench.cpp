// Simulated seconds per CPU second of the simulated world in lockstep under
// the real drivers (URG, AscTec, DroneCAN; with and without the camera
// rendering at 20 Hz), hovering at 1 m in a hold with its structure. One
// iteration is one simulated second in 1 ms ticks. The flight image's own
// loops (estimation, control) are not in it: the 10x for the whole
// lockstep flight leaves them the rest.
#include <benchmark/benchmark.h>

#include "sim_world_rig.hpp"

using namespace sim_world_test;

namespace {

void run(benchmark::State& state, bool with_camera) {
  world::SimWorldConfig cfg = world_config();  // the default hold: frames, pillars, clutter
  cfg.seed = 9;
  cfg.start_x = 4.0;  // walls within the URG's 5.6 m
  cfg.start_y = 4.0;
  Rig rig(cfg, {.urg = true, .asctec = true, .camera = with_camera, .can = true});
  auto drain_all = [&](TimeNs) {
    while (rig.camera && rig.camera->take_frame()) {
    }
    drain(rig.scans);
    drain(rig.attitude);
    drain(rig.imu);
    drain(rig.height);
    drain(rig.battery);
    drain(rig.rc);
    drain(rig.flight);
    drain(rig.node->battery_samples());
    drain(rig.node->range_samples());
    hal::sim::TrackerFix f;
    while (rig.world.pop_tracker_fix(f)) {
    }
  };
  rig.take_off(1.0, 3 * kNsPerS);
  drain_all(0);
  const auto frames0 = rig.world.counters().frames_rendered;
  const auto scans0 = rig.world.counters().scans;
  std::int64_t seconds = 0;
  for (auto _ : state) {
    rig.hover_for(1 * kNsPerS, drain_all);
    ++seconds;
  }
  state.counters["sim_s_per_cpu_s"] = benchmark::Counter(static_cast<double>(seconds), benchmark::Counter::kIsRate);
  state.counters["frames_per_sim_s"] =
      static_cast<double>(rig.world.counters().frames_rendered - frames0) / static_cast<double>(seconds);
  state.counters["scans_per_sim_s"] = static_cast<double>(rig.world.counters().scans - scans0) / static_cast<double>(seconds);
  if (rig.world.vehicle().truth().on_ground) state.SkipWithError("the vehicle is not flying");
}

void BM_WorldWithCamera(benchmark::State& state) { run(state, true); }
void BM_WorldWithoutCamera(benchmark::State& state) { run(state, false); }

}  // namespace

BENCHMARK(BM_WorldWithCamera)->Unit(benchmark::kMillisecond)->MinTime(5.0);
BENCHMARK(BM_WorldWithoutCamera)->Unit(benchmark::kMillisecond)->MinTime(5.0);
BENCHMARK_MAIN();
