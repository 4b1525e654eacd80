// Cost of one 200 Hz control step: mission executive (failsafe evaluation,
// state machine, reference generation, position controller) while flying
// between waypoints, and, for scale, one 5 ms step of the simulated vehicle.
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "tests/support/control_rig.hpp"

namespace {

struct Flight : test_support::ControlRig {
  Flight() : ControlRig(hal::sim::SimVehicleConfig{}, 3) {
    held_battery_voltage = 12.0;  // the benchmark must not end on a battery failsafe
    control::Mission m;
    m.takeoff_height = 1.5;
    // A long back-and-forth so that the benchmark stays in flight.
    for (int i = 0; i < 100; ++i) m.waypoints.push_back({i % 2 ? 16.0 : 4.0, 7, 3, 0, 0, i % 4 == 0});
    start_clock();
    if (!exec.start(m, now, est, health).ok()) std::abort();  // the bench must fly
    for (int i = 0; i < 200 * 10; ++i) {  // airborne, on the way
      cycle();
      control::MissionEvent e;
      while (exec.pop_event(e)) {
      }
    }
  }
};

void BM_ControlStep(benchmark::State& state) {
  Flight f;
  for (auto _ : state) {
    // Time only the control step; the vehicle advances outside the timing.
    state.PauseTiming();
    f.now += f.period;
    f.vehicle.advance_to(f.now);
    f.sense();
    state.ResumeTiming();
    const auto& out = f.control_step();
    benchmark::DoNotOptimize(out.setpoint.thrust);
    state.PauseTiming();
    f.command(out);
    control::MissionEvent e;
    while (f.exec.pop_event(e)) {
    }
    state.ResumeTiming();
  }
  state.counters["airborne"] = f.exec.airborne() ? 1 : 0;
}
BENCHMARK(BM_ControlStep);

void BM_ControlStepBatch(benchmark::State& state) {
  // Without PauseTiming's own overhead: 200 control steps on a frozen estimate.
  Flight f;
  for (auto _ : state) {
    for (int i = 0; i < 200; ++i) {
      f.now += f.period;
      f.est.stamp = f.now;
      f.health.last_height_ns = f.health.last_autopilot_ns = f.health.last_base_ns = f.now;
      benchmark::DoNotOptimize(f.control_step().setpoint.thrust);
    }
  }
  state.SetItemsProcessed(state.iterations() * 200);
}
BENCHMARK(BM_ControlStepBatch);

void BM_SimVehicle5ms(benchmark::State& state) {
  Flight f;
  for (auto _ : state) {
    f.now += f.period;
    f.vehicle.advance_to(f.now);
    benchmark::DoNotOptimize(f.vehicle.truth().position.x());
  }
}
BENCHMARK(BM_SimVehicle5ms);

}  // namespace

BENCHMARK_MAIN();
