// The estimation loop's cycle with every source on, over a simulated flight
// (tests/estimation/fusion/fusion_scenario.hpp: IMU and attitude at 100 Hz,
// baro at 50 Hz, ground-camera increments at 20 Hz, scans at 10 Hz with the
// mirror sectors, tracker at 10 Hz), through the driver rings as on the
// vehicle (tests/estimation/loop/loop_rig.hpp), the laser worker run after
// each cycle as fusion_replay does.
//
// Prints the wall time of EstimationLoop::step() (p50, p99, p99.9, max) and
// the cycles over the 10 ms period, the same for the thread's CPU time in the
// step (the wall time less the time it was descheduled), and the laser worker's time per scan
// (process_ready() calls that processed a scan), for the simulated minutes
// asked (default 60: an hour, 360 000 cycles).
//   estimation_loop_cycle_bench [MINUTES] [--publish-through-camera]
// --publish-through-camera: with FusionConfig::publish_through_camera on (the
// published estimate carried through the queued camera increments, issue 17).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <vector>

#include "tests/estimation/loop/loop_rig.hpp"

using namespace loop_test;

namespace {

struct Percentiles {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;
};

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  p.p50 = at(0.5);
  p.p99 = at(0.99);
  p.p999 = at(0.999);
  p.max = v.back();
  return p;
}

// This thread's CPU time: what the cycle costs, without the time the thread
// spent descheduled (the wall time has both; on a loaded machine the second dominates the tail).
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace

int main(int argc, char** argv) {
  double minutes = 60.0;
  bool through_camera = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--publish-through-camera") == 0) {
      through_camera = true;
    } else {
      minutes = std::atof(argv[i]);
      if (!(minutes > 0.0)) {
        std::fprintf(stderr, "usage: estimation_loop_cycle_bench [MINUTES > 0] [--publish-through-camera]\n");
        return 2;
      }
    }
  }
  const TimeNs duration = static_cast<TimeNs>(minutes * 60.0 * 1e9);
  const TimeNs chunk = 10 * kSec;  // the flight is generated 10 s at a time (a scan is 4 KB)
  Options o;
  if (through_camera) o.configure = [](estimation::fusion::FusionConfig& c) { c.publish_through_camera = true; };
  std::printf("publish_through_camera %s\n", through_camera ? "on" : "off");
  auto rig = std::make_unique<Rig>(config(o));
  RingSink sink(*rig);
  const Truth s0 = truth(0);
  rig->loop.initialise(0, s0.p, s0.yaw);

  std::vector<double> cycle_us, cycle_cpu_us, scan_us;
  cycle_us.reserve(static_cast<std::size_t>(duration / (10 * kMs)) + 1);
  cycle_cpu_us.reserve(cycle_us.capacity());
  scan_us.reserve(static_cast<std::size_t>(duration / (100 * kMs)) + 1);
  std::uint64_t cycle = 0, over_period = 0, cpu_over_period = 0, valid = 0;
  using clock = std::chrono::steady_clock;
  std::vector<Delivery> leftover;  // samples of a chunk that arrive after its last cycle
  for (TimeNs from = 0; from < duration; from += chunk) {
    std::vector<Delivery> d = deliveries(o, from + chunk - 10 * kMs, from);
    d.insert(d.begin(), leftover.begin(), leftover.end());
    std::stable_sort(d.begin(), d.end(), [](const Delivery& a, const Delivery& b) { return a.arrival < b.arrival; });
    std::size_t next = 0;
    for (TimeNs now = from + 10 * kMs; now <= from + chunk && now <= duration; now += 10 * kMs) {
      while (next < d.size() && d[next].arrival <= now) d[next++].push(sink);
      const double c0 = thread_cpu_us();
      const auto w0 = clock::now();
      rig->loop.step({cycle++, now, now});
      const auto w1 = clock::now();
      const double c1 = thread_cpu_us();
      const int scans = rig->laser_worker.process_ready();
      const auto w2 = clock::now();
      rig->collect();
      rig->bytes.clear();
      const double us = std::chrono::duration<double, std::micro>(w1 - w0).count();
      cycle_us.push_back(us);
      if (us > 10'000.0) ++over_period;
      cycle_cpu_us.push_back(c1 - c0);
      if (c1 - c0 > 10'000.0) ++cpu_over_period;
      if (scans > 0) scan_us.push_back(std::chrono::duration<double, std::micro>(w2 - w1).count() / scans);
      if (rig->loop.core().estimate().position_valid) ++valid;
    }
    leftover.assign(d.begin() + static_cast<std::ptrdiff_t>(next), d.end());
  }
  const Percentiles c = percentiles(cycle_us), cc = percentiles(cycle_cpu_us), s = percentiles(scan_us);
  const auto& e = rig->loop.core().estimate();
  std::printf("simulated %.1f min, %llu cycles (every source on), position valid %.4f of cycles\n", minutes,
              static_cast<unsigned long long>(cycle), static_cast<double>(valid) / static_cast<double>(cycle));
  std::printf("EstimationLoop::step  p50 %.1f us  p99 %.1f us  p99.9 %.1f us  max %.1f us  over 10 ms: %llu\n", c.p50,
              c.p99, c.p999, c.max, static_cast<unsigned long long>(over_period));
  std::printf("  its thread CPU     p50 %.1f us  p99 %.1f us  p99.9 %.1f us  max %.1f us  over 10 ms: %llu\n", cc.p50,
              cc.p99, cc.p999, cc.max, static_cast<unsigned long long>(cpu_over_period));
  std::printf("laser worker per scan p50 %.1f us  p99 %.1f us  max %.1f us  (%zu scans, %llu valid, %llu stale "
              "attitude, %llu outputs lost)\n",
              s.p50, s.p99, s.max, scan_us.size(), static_cast<unsigned long long>(rig->laser_worker.counters().valid),
              static_cast<unsigned long long>(rig->laser_worker.counters().stale_attitude),
              static_cast<unsigned long long>(rig->laser_worker.counters().output_full));
  std::printf("fusion: late %llu, overflowed %llu, invalid %llu; laser used %llu, mirror used %llu, camera used %llu, "
              "tracker used %llu\n",
              static_cast<unsigned long long>(e.late_inputs), static_cast<unsigned long long>(e.overflowed_inputs),
              static_cast<unsigned long long>(e.invalid_inputs),
              static_cast<unsigned long long>(e.sources[static_cast<std::size_t>(estimation::fusion::Source::laser)].used),
              static_cast<unsigned long long>(e.sources[static_cast<std::size_t>(estimation::fusion::Source::mirror_height)].used),
              static_cast<unsigned long long>(e.sources[static_cast<std::size_t>(estimation::fusion::Source::ground_camera)].used),
              static_cast<unsigned long long>(e.sources[static_cast<std::size_t>(estimation::fusion::Source::tracker)].used));
  return 0;
}
