#pragma once
// The vehicle's clock: CLOCK_MONOTONIC, absolute-deadline sleeps.
#include "hal/clock.hpp"

namespace hal::posix {

class MonotonicClock final : public Clock {
 public:
  TimeNs now() const noexcept override;
  // clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), restarted on EINTR.
  void sleep_until(TimeNs deadline) noexcept override;
  bool is_virtual() const noexcept override { return false; }
};

}  // namespace hal::posix
