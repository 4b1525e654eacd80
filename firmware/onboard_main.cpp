// The flight image's main: wires the components onto the vehicle's HAL
// (hal/posix), starts their loops, and runs until SIGINT or SIGTERM.
//
// What runs here today (the topology below is what --help prints):
//   estimation loop, 100 Hz, SCHED_FIFO 70
//   control loop,    200 Hz, SCHED_FIFO 80
// Each loop reports its timing; later components add their steps to them.
#include <pthread.h>
#include <signal.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "firmware/build_info.hpp"
#include "firmware/loop_thread.hpp"
#include "hal/posix/monotonic_clock.hpp"

namespace {

struct LoopSpec {
  const char* name;
  double rate_hz;
  int fifo_priority;
  const char* steps;  // what the loop runs, for --help
};

constexpr LoopSpec kLoops[] = {
    {"estimation", 100.0, 70, "publish-status"},
    {"control", 200.0, 80, "publish-status"},
};

struct Options {
  bool realtime = true;
  double run_for_s = 0;        // 0: until a signal
  double status_period_s = 10; // 0: no periodic status
};

void print_version() {
  std::printf("inspection-mav %s (%s), target %s, %s build\n", firmware::kVersion, firmware::kGitRevision,
              firmware::kBuildTarget, firmware::kBuildType);
}

void print_help() {
  print_version();
  std::printf(
      "\nOnboard flight software of the vessel-inspection MAV.\n\n"
      "usage: inspection-mav [--version] [--help] [--no-realtime] [--run-for SECONDS]\n"
      "                      [--status-period SECONDS]\n\n"
      "  --no-realtime          do not ask for SCHED_FIFO, mlockall or a pinned CPU\n"
      "  --run-for SECONDS      stop by itself after this long (default: until SIGINT/SIGTERM)\n"
      "  --status-period S      print each loop's timing every S seconds (0: never; default 10)\n\n"
      "components wired in this image:\n"
      "  hal        posix: CLOCK_MONOTONIC, absolute-deadline sleeps\n");
  for (const LoopSpec& l : kLoops) {
    std::printf("  loop       %-10s %6.1f Hz  SCHED_FIFO %d  steps: %s\n", l.name, l.rate_hz, l.fifo_priority,
                l.steps);
  }
}

bool parse_seconds(const char* text, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || v < 0) return false;
  out = v;
  return true;
}

// Returns 0 to go on, or the exit status to stop with (after printing).
int parse_args(int argc, char** argv, Options& opt) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--version") {
      print_version();
      return -1;
    }
    if (a == "--help" || a == "-h") {
      print_help();
      return -1;
    }
    if (a == "--no-realtime") {
      opt.realtime = false;
    } else if ((a == "--run-for" || a == "--status-period") && i + 1 < argc) {
      double& target = (a == "--run-for") ? opt.run_for_s : opt.status_period_s;
      if (!parse_seconds(argv[++i], target)) {
        std::fprintf(stderr, "inspection-mav: %s needs a number of seconds >= 0, got '%s'\n", argv[i - 1], argv[i]);
        return 2;
      }
    } else {
      std::fprintf(stderr, "inspection-mav: unknown or incomplete option '%s' (see --help)\n", argv[i]);
      return 2;
    }
  }
  return 0;
}

void print_status(const std::vector<std::unique_ptr<firmware::LoopThread>>& loops) {
  for (const auto& l : loops) {
    const firmware::LoopStatus& s = l->status();
    std::fprintf(stderr,
                 "inspection-mav: %-10s cycles %llu overruns %llu resyncs %llu lateness p50 %.0f us p99 %.0f us "
                 "max %.0f us, exec max %.0f us%s\n",
                 l->executive().name().c_str(), static_cast<unsigned long long>(s.cycles),
                 static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.resyncs),
                 static_cast<double>(s.lateness_p50) * 1e-3, static_cast<double>(s.lateness_p99) * 1e-3,
                 static_cast<double>(s.lateness_max) * 1e-3, static_cast<double>(s.exec_max) * 1e-3,
                 s.realtime ? ", SCHED_FIFO" : "");
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (const int rc = parse_args(argc, argv, opt); rc != 0) return rc < 0 ? 0 : rc;

  // Block the stop signals in every thread; this one waits for them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  print_version();
  hal::posix::MonotonicClock clock;
  std::vector<std::unique_ptr<firmware::LoopThread>> loops;
  for (const LoopSpec& spec : kLoops) {
    hal::posix::RealtimeConfig rt;
    if (opt.realtime) {
      rt.fifo_priority = spec.fifo_priority;
      rt.lock_memory = true;
      rt.prefault_stack = 256 * 1024;
    }
    loops.push_back(std::make_unique<firmware::LoopThread>(spec.name, clock, spec.rate_hz, rt));
  }
  for (auto& l : loops) l->start();
  std::fprintf(stderr, "inspection-mav: running %zu loops; SIGINT or SIGTERM stops\n", loops.size());

  const hal::TimeNs start = clock.now();
  const hal::TimeNs stop_at = opt.run_for_s > 0 ? start + hal::from_seconds(opt.run_for_s) : 0;
  const hal::TimeNs status_period = opt.status_period_s > 0 ? hal::from_seconds(opt.status_period_s) : 0;
  hal::TimeNs next_status = status_period ? start + status_period : 0;
  int received = 0;
  for (;;) {
    // Wake at the nearer of the next status line and the stop time.
    hal::TimeNs wake = start + 3600 * hal::kNsPerS;
    if (next_status && next_status < wake) wake = next_status;
    if (stop_at && stop_at < wake) wake = stop_at;
    const hal::TimeNs wait = wake - clock.now();
    timespec ts{};
    if (wait > 0) {
      ts.tv_sec = static_cast<time_t>(wait / hal::kNsPerS);
      ts.tv_nsec = static_cast<long>(wait % hal::kNsPerS);
    }
    const int sig = sigtimedwait(&stop_signals, nullptr, &ts);
    if (sig > 0) {
      received = sig;
      break;
    }
    const hal::TimeNs now = clock.now();
    if (stop_at && now >= stop_at) break;
    if (next_status && now >= next_status) {
      print_status(loops);
      next_status += status_period;
    }
  }
  for (auto& l : loops) l->stop_and_join();
  print_status(loops);
  std::fprintf(stderr, "inspection-mav: stopped (%s), all loops joined\n",
               received ? strsignal(received) : "run time elapsed");
  return 0;
}
