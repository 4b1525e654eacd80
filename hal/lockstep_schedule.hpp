#pragma once
// The simulation's one thread of time: periodic tasks (the loops' cycles, the
// drivers' and emulators' passes, the simulated world) run in deadline order
// on a VirtualClock, each at its own rate, as on the vehicle but without a
// thread or a wait. The clock moves to each deadline before its task runs.
// Tasks due at the same instant run in the order they were added, so the
// order of steps is stated where the schedule is built, and a run is
// deterministic (same tasks, same order, same ticks).
//
// Each step's wall time (steady clock around the call) goes into a histogram
// per task: the loop timing percentiles of a lockstep run (wall_time(i)).
//
// add() allocates (before run); run_until() does not.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hal/latency_histogram.hpp"
#include "hal/rate_executive.hpp"
#include "hal/virtual_clock.hpp"

namespace hal {

class LockstepSchedule {
 public:
  using TaskFn = std::function<void(const Tick&)>;

  // Told around every step (tests: an allocation counter per task).
  class Observer {
   public:
    virtual ~Observer() = default;
    virtual void before(std::size_t task, const Tick& tick) = 0;
    virtual void after(std::size_t task, const Tick& tick) = 0;
  };

  explicit LockstepSchedule(VirtualClock& clock) : clock_(clock) {}

  // A task every `period` from `first` on (first < 0: from the clock's now).
  // Returns its index.
  std::size_t add(std::string name, TimeNs period, TaskFn fn, TimeNs first = -1);

  // Runs every task due up to and including `until`, in deadline order; the
  // clock ends at `until`. Stops early when request_stop() is called (from a
  // task): the clock then stays at the deadline of the task that asked.
  void run_until(TimeNs until);
  void request_stop() noexcept { stop_ = true; }
  bool stopped() const noexcept { return stop_; }

  std::size_t size() const noexcept { return tasks_.size(); }
  const std::string& name(std::size_t i) const { return tasks_[i].name; }
  std::uint64_t cycles(std::size_t i) const { return tasks_[i].cycle; }
  // Wall time each run of task i took [ns], over every run_until so far.
  const LatencyHistogram& wall_time(std::size_t i) const { return tasks_[i].wall; }
  // nullptr: none (the default). The observer outlives the runs.
  void set_observer(Observer* o) noexcept { observer_ = o; }

 private:
  struct Task {
    std::string name;
    TimeNs period;
    TimeNs next;
    std::uint64_t cycle = 0;
    TaskFn fn;
    LatencyHistogram wall{};
  };
  VirtualClock& clock_;
  std::vector<Task> tasks_;
  Observer* observer_ = nullptr;
  bool stop_ = false;
};

}  // namespace hal
