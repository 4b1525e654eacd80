#pragma once
// A fixed-rate executive: runs an ordered set of steps once per period on
// absolute deadlines, and reports its own timing.
//
// - Deadlines are absolute (start + k * period), so lateness never accumulates.
// - An overrun is a cycle whose steps finished after the next deadline.
// - Falling more than one whole period behind resynchronises the schedule to
//   "now" (the missed cycles are counted as skipped, not run in a burst).
// - Steps are registered before start; the loop body neither allocates, nor
//   locks, nor blocks (tests/hal/rate_executive_alloc_test.cpp proves it).
// - Under a virtual clock the loop runs deterministically, as fast as the CPU
//   allows: sleep_until() moves virtual time, and steps see the same times on
//   every run.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hal/clock.hpp"
#include "hal/latency_histogram.hpp"

namespace hal {

// What a step is told each cycle.
struct Tick {
  std::uint64_t cycle;  // 0, 1, 2, ... (skipped cycles leave gaps)
  TimeNs deadline;      // the cycle's scheduled start
  TimeNs now;           // when the cycle actually started
};

struct StepTiming {
  std::string name;
  LatencyHistogram exec;  // execution time of this step
};

struct LoopTiming {
  std::uint64_t cycles = 0;    // cycles run
  std::uint64_t overruns = 0;  // cycles that ended after the next deadline
  std::uint64_t resyncs = 0;   // times the schedule was reset to now
  std::uint64_t skipped = 0;   // cycles dropped by resynchronisation
  LatencyHistogram lateness;   // wake-up time minus deadline
  LatencyHistogram exec;       // time to run all steps
};

class RateExecutive {
 public:
  using StepFn = std::function<void(const Tick&)>;

  RateExecutive(std::string name, Clock& clock, TimeNs period);
  RateExecutive(const RateExecutive&) = delete;
  RateExecutive& operator=(const RateExecutive&) = delete;

  // Only before run(). Steps run in the order they were added.
  void add_step(std::string name, StepFn fn);

  // Runs until request_stop() (from any thread or from a step), or until
  // max_cycles cycles have run (0: no limit). The first deadline is now().
  void run(std::uint64_t max_cycles = 0);
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }
  bool stop_requested() const noexcept { return stop_.load(std::memory_order_acquire); }

  const std::string& name() const noexcept { return name_; }
  TimeNs period() const noexcept { return period_; }
  std::size_t step_count() const noexcept { return steps_.size(); }
  const std::vector<StepTiming>& step_timing() const noexcept { return step_timing_; }
  // Read after run() returns, or from a step (same thread).
  const LoopTiming& timing() const noexcept { return timing_; }

 private:
  std::string name_;
  Clock& clock_;
  TimeNs period_;
  std::vector<StepFn> steps_;
  std::vector<StepTiming> step_timing_;
  LoopTiming timing_;
  std::atomic<bool> stop_{false};
  bool running_ = false;
};

}  // namespace hal
