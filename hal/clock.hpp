#pragma once
// The clock every component reads. Two implementations behind one interface:
// the vehicle's monotonic clock (hal/posix/monotonic_clock.hpp) and a virtual
// clock for simulation and replay (hal/virtual_clock.hpp).
#include "hal/time.hpp"

namespace hal {

class Clock {
 public:
  virtual ~Clock() = default;
  // Monotonic nanoseconds. Never goes backwards.
  virtual TimeNs now() const noexcept = 0;
  // Returns once now() >= deadline. A real clock sleeps on an absolute
  // deadline; a lockstep virtual clock advances itself to the deadline.
  virtual void sleep_until(TimeNs deadline) noexcept = 0;
  // True when time only moves when told (simulation, replay).
  virtual bool is_virtual() const noexcept = 0;
};

}  // namespace hal
