#pragma once
// The clock of the serial device emulators (URG, AscTec) when they run on a
// pseudo-terminal with their own thread: they stand in for hardware on the
// far side of the pty, so they live in real time on the vehicle's own clock,
// hal::posix::MonotonicClock (the one the driver under test reads). Their
// waits are cut into slices so that an emulator's stop() is seen within one
// slice. In lockstep (attach() + step(now)) they read no clock: the
// simulation passes the virtual time in.
#include <atomic>

#include "hal/posix/monotonic_clock.hpp"

namespace hal::sim {

class EmulatorClock {
 public:
  static constexpr TimeNs kSlice = 5 * kNsPerMs;

  TimeNs now() const noexcept { return clock_.now(); }

  // Sleeps until `deadline`, a slice at a time, or until `stop` is set.
  // Returns true when the deadline was reached, false when stopped first.
  bool sleep_until(TimeNs deadline, const std::atomic<bool>& stop) noexcept {
    while (!stop.load()) {
      const TimeNs t = clock_.now();
      if (t >= deadline) return true;
      clock_.sleep_until(deadline - t > kSlice ? t + kSlice : deadline);
    }
    return false;
  }
  bool sleep_for(TimeNs duration, const std::atomic<bool>& stop) noexcept {
    return sleep_until(now() + duration, stop);
  }

 private:
  posix::MonotonicClock clock_;
};

}  // namespace hal::sim
