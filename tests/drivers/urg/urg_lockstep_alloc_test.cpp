// The URG driver's step() allocates nothing once running, in lockstep: while
// streaming, through corrupted lines and garbage, and across an unplug and
// the reconnect that follows.
#include <catch2/catch.hpp>

#include "tests/drivers/urg/urg_lockstep_rig.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace urg_lockstep;

TEST_CASE("the URG driver's step allocates nothing while streaming, through faults and a reconnect") {
  Lockstep r;
  r.run_for(500 * hal::kNsPerMs);  // construction and the first session may allocate
  REQUIRE(r.driver.status().state == drivers::urg::UrgState::streaming);
  std::size_t allocations = 0;
  std::size_t steps = 0;
  auto run = [&](hal::TimeNs d) {
    const hal::TimeNs end = r.clock.now() + d;
    while (r.clock.now() < end) {
      r.advance();  // the emulator allocates freely: it is not on the vehicle
      test_support::AllocationCounter a;
      r.driver.step(0);
      allocations += a.count();
      ++steps;
      r.collect();
    }
  };
  const std::size_t scans_before = r.scans.size();
  run(hal::kNsPerS);
  r.emu.corrupt_sums(2);
  r.emu.inject_garbage(30);
  run(hal::kNsPerS);
  r.emu.disconnect_for(300 * hal::kNsPerMs);
  run(1500 * hal::kNsPerMs);
  CHECK(steps == 3500);
  CHECK(r.driver.status().connects == 2);
  CHECK(r.scans.size() - scans_before >= 25);  // it did work while counted
  CHECK(allocations == 0);
}
