#pragma once
// The estimation loop wired as on the vehicle (driver rings in, latest-value
// buffers and the log ring out), fed by the synthetic flight of
// tests/estimation/fusion/fusion_scenario.hpp through driver-typed samples.
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "estimation/loop/estimation_loop.hpp"
#include "estimation/loop/laser_odometry_worker.hpp"
#include "tests/estimation/fusion/fusion_scenario.hpp"

namespace loop_test {

using namespace fusion_test;
namespace el = estimation::loop;
namespace ef = estimation::fusion;

struct Rig {
  hal::SpscRing<msg::AttitudeSample> attitude{256};
  hal::SpscRing<msg::ImuSample> imu{256};
  hal::SpscRing<msg::HeightSample> baro{128};
  hal::SpscRing<msg::LaserScan> scans{8};
  hal::SpscRing<ef::OdometryInput> laser{16};
  hal::SpscRing<ef::HeightInput> mirror{16};
  hal::SpscRing<ef::OdometryInput> camera{32};
  hal::SpscRing<ef::TrackerInput> tracker{32};
  hal::TripleBuffer<msg::VehicleEstimate> control{msg::VehicleEstimate{}};
  hal::TripleBuffer<ef::FusedEstimate> telemetry{ef::FusedEstimate{}};
  hal::SpscRing<el::LogBlock> log{64};
  el::LaserOdometryWorker laser_worker;  // run synchronously after each cycle, as fusion_replay does
  bool run_worker = true;                // fly() runs it (false: the test does)
  el::EstimationLoop loop;
  std::vector<std::uint8_t> bytes;  // the log as the writer thread would have written it
  el::LogBlock block;
  msg::LaserScan scan_buffer;

  explicit Rig(const ef::FusionConfig& config)
      : laser_worker(config, scans, laser, mirror),
        loop(config, el::LoopSources{&attitude, &imu, &baro, &laser, &camera, nullptr, &tracker, &mirror},
             outputs()) {
    bytes.assign(std::begin(el::kLogMagic), std::end(el::kLogMagic));
  }
  el::LoopOutputs outputs() {
    el::LoopOutputs o{&control, &telemetry, &log};
    o.laser_attitude = &laser_worker.attitude_in();
    return o;
  }
  void collect() {
    while (log.try_pop(block)) bytes.insert(bytes.end(), block.bytes.begin(), block.bytes.begin() + block.size);
  }
};

// Turns the scenario's samples into what the drivers would have pushed.
struct RingSink final : Sink {
  explicit RingSink(Rig& r) : rig(r) {}
  Rig& rig;
  void attitude(const ef::AttitudeInput& in) override {
    rig.attitude.try_push({in.t, in.roll, in.pitch, in.yaw});
  }
  void imu(const ef::ImuInput& in) override {
    msg::ImuSample s;
    s.t_ns = in.t;
    for (int i = 0; i < 3; ++i) {
      s.gyro_rad_s[static_cast<std::size_t>(i)] = in.gyro(i);
      s.acc_m_s2[static_cast<std::size_t>(i)] = in.accel(i);
    }
    rig.imu.try_push(s);
  }
  void baro(const ef::HeightInput& in) override { rig.baro.try_push({in.t, in.height, 0.0}); }
  void scan(const ef::ScanInput& in) override {
    msg::LaserScan& s = rig.scan_buffer;
    s.count = static_cast<std::uint16_t>(in.count);
    s.step_period_ns = 100'000'000 / 1024;
    s.scan_period_ns = 100'000'000;
    s.stamp_ns = in.t - s.step_period_ns * (in.count / 2);
    for (int i = 0; i < in.count; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      s.angle_rad[k] = static_cast<float>(in.angle_min + in.angle_increment * i);
      s.range_m[k] = in.ranges[k] > 0.0f ? in.ranges[k] : std::numeric_limits<float>::quiet_NaN();
    }
    rig.scans.try_push(s);
  }
  void camera(const ef::OdometryInput& in) override { rig.camera.try_push(in); }
  void tracker(const ef::TrackerInput& in) override { rig.tracker.try_push(in); }
};

// Flies the scenario through the loop at 100 Hz; `each` sees every cycle.
template <typename F>
void fly(Rig& rig, const Options& o, TimeNs duration, F&& each) {
  const std::vector<Delivery> d = deliveries(o, duration);
  RingSink sink(rig);
  const Truth s0 = truth(0);
  rig.loop.initialise(0, s0.p, s0.yaw);
  std::size_t next = 0;
  std::uint64_t cycle = 0;
  for (TimeNs now = 10 * kMs; now <= duration; now += 10 * kMs) {
    while (next < d.size() && d[next].arrival <= now) d[next++].push(sink);
    const hal::Tick tick{cycle++, now, now};
    each(tick);
    if (rig.run_worker) rig.laser_worker.process_ready();
    rig.collect();
  }
}

}  // namespace loop_test
