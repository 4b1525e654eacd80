#include "hal/rate_executive.hpp"

#include <stdexcept>
#include <utility>

namespace hal {

RateExecutive::RateExecutive(std::string name, Clock& clock, TimeNs period)
    : name_(std::move(name)), clock_(clock), period_(period) {
  if (period_ <= 0) throw std::invalid_argument("RateExecutive '" + name_ + "': period must be positive");
}

void RateExecutive::add_step(std::string name, StepFn fn) {
  if (running_) throw std::logic_error("RateExecutive '" + name_ + "': steps must be added before run()");
  if (!fn) throw std::invalid_argument("RateExecutive '" + name_ + "': empty step '" + name + "'");
  steps_.push_back(std::move(fn));
  step_timing_.push_back(StepTiming{std::move(name), {}});
}

void RateExecutive::run(std::uint64_t max_cycles) {
  running_ = true;
  TimeNs deadline = clock_.now();
  std::uint64_t cycle = 0;
  std::uint64_t ran = 0;
  while (!stop_requested() && (max_cycles == 0 || ran < max_cycles)) {
    clock_.sleep_until(deadline);
    const TimeNs start = clock_.now();
    timing_.lateness.record(start - deadline);

    const Tick tick{cycle, deadline, start};
    TimeNs t0 = start;
    for (std::size_t i = 0; i < steps_.size(); ++i) {
      steps_[i](tick);
      const TimeNs t1 = clock_.now();
      step_timing_[i].exec.record(t1 - t0);
      t0 = t1;
    }
    const TimeNs end = t0;
    timing_.exec.record(end - start);
    ++timing_.cycles;
    ++ran;

    deadline += period_;
    ++cycle;
    if (end > deadline) ++timing_.overruns;
    // More than a whole period behind: start again from now rather than run
    // the missed cycles back to back.
    if (end - deadline > period_) {
      const auto missed = static_cast<std::uint64_t>((end - deadline) / period_);
      timing_.skipped += missed;
      cycle += missed;
      deadline += static_cast<TimeNs>(missed) * period_;
      ++timing_.resyncs;
    }
  }
  running_ = false;
}

}  // namespace hal
