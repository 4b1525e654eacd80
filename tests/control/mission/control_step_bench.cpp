// Cost of one 200 Hz control step: mission executive (failsafe evaluation,
// state machine, reference generation, position controller) while flying
// between waypoints, and, for scale, one 5 ms step of the simulated vehicle.
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "control/mission/mission_executive.hpp"
#include "control/position/low_level_commander.hpp"
#include "tests/support/sim_arm7.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"

namespace {

struct Flight {
  hal::sim::SimulatedVehicle vehicle{hal::sim::SimVehicleConfig{}, 3};
  control::MissionExecutive exec{control::ExecutiveConfig{}};
  control::LowLevelCommander commander;
  msg::VehicleEstimate est;
  control::HealthInputs health;
  hal::TimeNs now = hal::kNsPerS;
  const hal::TimeNs period = hal::period_from_hz(200);

  Flight() {
    vehicle.place_on_floor(2, 2, 0);
    control::Mission m;
    m.takeoff_height = 1.5;
    // A long back-and-forth so that the benchmark stays in flight.
    for (int i = 0; i < 100; ++i) m.waypoints.push_back({i % 2 ? 16.0 : 4.0, 7, 3, 0, 0, i % 4 == 0});
    vehicle.advance_to(now);
    sense();
    if (!exec.start(m, now, est, health).ok()) std::abort();  // the bench must fly
    for (int i = 0; i < 200 * 10; ++i) cycle();  // airborne, on the way
  }
  void sense() {
    const auto m = vehicle.measure();
    est.stamp = m.t;
    est.position = m.position;
    est.velocity = m.velocity;
    est.roll = m.roll;
    est.pitch = m.pitch;
    est.yaw = m.yaw;
    est.position_valid = est.height_valid = true;
    est.position_sigma = 0.03;
    est.height = m.height;
    health.last_height_ns = health.last_autopilot_ns = health.last_base_ns = now;
    health.battery_voltage = 12.0;  // held: the benchmark must not end on a battery failsafe
    health.motors_running = vehicle.truth().motors_on;
  }
  const control::ExecutiveOutput& control_step() { return exec.step(now, est, health); }
  // The motor sequences and the CTRL_INPUT, as the image sends them.
  void command(const control::ExecutiveOutput& out) {
    test_support::command_vehicle(commander, vehicle, now, out.setpoint, out.commanding);
  }
  void cycle() {
    now += period;
    vehicle.advance_to(now);
    sense();
    command(control_step());
    control::MissionEvent e;
    while (exec.pop_event(e)) {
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
