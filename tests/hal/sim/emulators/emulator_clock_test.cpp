#include <atomic>
#include <catch2/catch.hpp>

#include "hal/posix/monotonic_clock.hpp"
#include "hal/sim/emulators/emulator_clock.hpp"

TEST_CASE("the emulators' clock is the vehicle's monotonic clock") {
  hal::sim::EmulatorClock clock;
  const hal::posix::MonotonicClock vehicle;
  const hal::TimeNs a = vehicle.now();
  const hal::TimeNs t = clock.now();
  const hal::TimeNs b = vehicle.now();
  CHECK(a <= t);
  CHECK(t <= b);
}

TEST_CASE("an emulator's sleep reaches its deadline when not stopped") {
  hal::sim::EmulatorClock clock;
  const std::atomic<bool> stop{false};
  // Longer than a slice, so it takes more than one.
  const hal::TimeNs deadline = clock.now() + 3 * hal::sim::EmulatorClock::kSlice;
  CHECK(clock.sleep_until(deadline, stop));
  CHECK(clock.now() >= deadline);
  CHECK(clock.sleep_for(0, stop));
}

TEST_CASE("an emulator's sleep gives up at once when it is stopped") {
  hal::sim::EmulatorClock clock;
  const std::atomic<bool> stop{true};
  const hal::TimeNs deadline = clock.now() + 3600 * hal::kNsPerS;  // would hang the test if ignored
  CHECK_FALSE(clock.sleep_until(deadline, stop));
  CHECK(clock.now() < deadline);
}
