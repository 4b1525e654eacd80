#include "hal/lockstep_schedule.hpp"

#include <chrono>
#include <utility>

namespace hal {

std::size_t LockstepSchedule::add(std::string name, TimeNs period, TaskFn fn, TimeNs first) {
  tasks_.push_back(Task{std::move(name), period > 0 ? period : 1, first < 0 ? clock_.now() : first, 0, std::move(fn), {}});
  return tasks_.size() - 1;
}

void LockstepSchedule::run_until(TimeNs until) {
  stop_ = false;
  while (!stop_) {
    // The earliest deadline; on a tie the task added first.
    Task* due = nullptr;
    for (Task& t : tasks_) {
      if (t.next <= until && (due == nullptr || t.next < due->next)) due = &t;
    }
    if (due == nullptr) break;
    clock_.advance_to(due->next);
    const Tick tick{due->cycle, due->next, clock_.now()};
    due->next += due->period;
    ++due->cycle;
    const std::size_t index = static_cast<std::size_t>(due - tasks_.data());
    if (observer_ != nullptr) observer_->before(index, tick);
    const auto w0 = std::chrono::steady_clock::now();
    due->fn(tick);
    due->wall.record(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - w0).count());
    if (observer_ != nullptr) observer_->after(index, tick);
  }
  if (!stop_) clock_.advance_to(until);
}

}  // namespace hal
