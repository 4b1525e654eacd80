#include "hal/virtual_clock.hpp"

#include <catch2/catch.hpp>

#include "hal/posix/monotonic_clock.hpp"

TEST_CASE("virtual clock moves only when told and never backwards") {
  hal::VirtualClock clock(100);
  CHECK(clock.is_virtual());
  CHECK(clock.now() == 100);
  CHECK(clock.now() == 100);
  clock.advance_by(50);
  CHECK(clock.now() == 150);
  clock.advance_to(120);  // the past: ignored
  CHECK(clock.now() == 150);
  clock.advance_by(-10);
  CHECK(clock.now() == 150);
  clock.sleep_until(1'000);  // lockstep: sleeping is moving time
  CHECK(clock.now() == 1'000);
}

TEST_CASE("monotonic clock sleeps until an absolute deadline") {
  hal::posix::MonotonicClock clock;
  CHECK_FALSE(clock.is_virtual());
  const hal::TimeNs t0 = clock.now();
  const hal::TimeNs deadline = t0 + 2 * hal::kNsPerMs;
  clock.sleep_until(deadline);
  CHECK(clock.now() >= deadline);
  clock.sleep_until(t0);  // a deadline in the past returns at once
  CHECK(clock.now() >= deadline);
}
