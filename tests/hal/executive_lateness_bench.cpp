// Lateness of the fixed-rate executive on this machine's monotonic clock:
// how late each cycle starts after its absolute deadline, at a given rate,
// with the default scheduler and with SCHED_FIFO + mlockall.
//
//   bench_executive_lateness [--rate HZ=200] [--seconds S=10] [--fifo-priority P=80]
//
// Prints one row per configuration: cycles, p50, p99, p99.9 and max lateness,
// overruns and resyncs. SCHED_FIFO needs root or CAP_SYS_NICE; without it the
// row says "refused" and measures the default scheduler again.
#include <pthread.h>
#include <sched.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/realtime.hpp"
#include "hal/rate_executive.hpp"

namespace {

struct Row {
  std::string label;
  hal::LoopTiming timing;
  bool fifo_granted = false;
};

Row measure(const char* label, double rate_hz, double seconds, int fifo_priority) {
  hal::posix::MonotonicClock clock;
  hal::posix::RealtimeConfig rt;
  rt.fifo_priority = fifo_priority;
  rt.lock_memory = fifo_priority > 0;
  rt.prefault_stack = fifo_priority > 0 ? 256 * 1024 : 0;
  Row row{label, {}, false};
  row.fifo_granted = hal::posix::configure_realtime_thread(rt, [](std::string_view line) {
                       std::fprintf(stderr, "bench_executive_lateness: %.*s\n", static_cast<int>(line.size()),
                                    line.data());
                     }).fifo;
  hal::RateExecutive exec(label, clock, hal::period_from_hz(rate_hz));
  // A small, fixed amount of work per cycle, like a control step.
  volatile double sink = 0;
  exec.add_step("work", [&](const hal::Tick& t) {
    double acc = 0;
    for (int i = 0; i < 2000; ++i) acc += static_cast<double>((t.cycle + static_cast<std::uint64_t>(i)) % 7);
    sink = acc;
  });
  exec.run(static_cast<std::uint64_t>(rate_hz * seconds));
  row.timing = exec.timing();
  if (fifo_priority > 0) {  // back to the default scheduler for the next row
    sched_param p{};
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
  }
  return row;
}

void print(const Row& r, int fifo_priority) {
  const auto us = [](hal::TimeNs ns) { return static_cast<double>(ns) * 1e-3; };
  const hal::LatencyHistogram& l = r.timing.lateness;
  std::printf("%-26s %8llu %9.1f %9.1f %9.1f %9.1f %9llu %8llu %9.1f\n",
              (r.label + (fifo_priority > 0 && !r.fifo_granted ? " (refused)" : "")).c_str(),
              static_cast<unsigned long long>(r.timing.cycles), us(l.percentile(0.5)), us(l.percentile(0.99)),
              us(l.percentile(0.999)), us(l.max()), static_cast<unsigned long long>(r.timing.overruns),
              static_cast<unsigned long long>(r.timing.resyncs), us(r.timing.exec.percentile(0.5)));
}

}  // namespace

int main(int argc, char** argv) {
  double rate = 200, seconds = 10;
  int prio = 80;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string_view a = argv[i];
    if (a == "--rate") rate = std::atof(argv[i + 1]);
    else if (a == "--seconds") seconds = std::atof(argv[i + 1]);
    else if (a == "--fifo-priority") prio = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_executive_lateness [--rate HZ] [--seconds S] [--fifo-priority P]\n");
      return 2;
    }
  }
  if (rate <= 0 || seconds <= 0) {
    std::fprintf(stderr, "bench_executive_lateness: rate and seconds must be positive\n");
    return 2;
  }
  std::printf("executive lateness at %.0f Hz over %.0f s per row (microseconds)\n", rate, seconds);
  std::printf("%-26s %8s %9s %9s %9s %9s %9s %8s %9s\n", "scheduler", "cycles", "p50", "p99", "p99.9", "max",
              "overruns", "resyncs", "exec p50");
  print(measure("SCHED_OTHER", rate, seconds, 0), 0);
  print(measure("SCHED_FIFO + mlockall", rate, seconds, prio), prio);
  return 0;
}
