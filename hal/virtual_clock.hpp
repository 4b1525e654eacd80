#pragma once
// A clock that advances only when told, for simulation and replay: runs are
// deterministic and as fast as the CPU allows.
//
// Lockstep: the thread that calls sleep_until() is the one that moves time
// forward, so a single-threaded loop (or a simulator that owns the schedule)
// runs without ever waiting. Other threads may read now() at any time.
#include <atomic>

#include "hal/clock.hpp"

namespace hal {

class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(TimeNs start = 0) noexcept : now_(start) {}

  TimeNs now() const noexcept override { return now_.load(std::memory_order_acquire); }
  void sleep_until(TimeNs deadline) noexcept override { advance_to(deadline); }
  bool is_virtual() const noexcept override { return true; }

  // Moves time to t; a t in the past is ignored (time never goes backwards).
  void advance_to(TimeNs t) noexcept {
    TimeNs cur = now_.load(std::memory_order_relaxed);
    while (t > cur && !now_.compare_exchange_weak(cur, t, std::memory_order_acq_rel)) {
    }
  }
  void advance_by(TimeNs dt) noexcept {
    if (dt > 0) now_.fetch_add(dt, std::memory_order_acq_rel);
  }

 private:
  static_assert(std::atomic<TimeNs>::is_always_lock_free, "64-bit atomics must be lock-free (i686 needs cmpxchg8b)");
  alignas(8) std::atomic<TimeNs> now_;
};

}  // namespace hal
