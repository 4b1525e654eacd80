// The AscTec link's step() allocates nothing once running, in lockstep:
// polling, commanding, through bad frames and across an unplug and reconnect.
#include <catch2/catch.hpp>

#include "tests/drivers/asctec/asctec_lockstep_rig.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace asctec_lockstep;

TEST_CASE("the AscTec link's step allocates nothing while polling and commanding, through faults and a reconnect") {
  Lockstep r;
  r.command_period = 20 * hal::kNsPerMs;
  r.run_for(300 * hal::kNsPerMs);  // construction and the first session may allocate
  REQUIRE(r.drv.status().state == drivers::asctec::AsctecLinkState::alive);
  std::size_t allocations = 0;
  std::size_t steps = 0;
  auto run = [&](hal::TimeNs d) {
    const hal::TimeNs end = r.clock.now() + d;
    while (r.clock.now() < end) {
      r.advance();  // the emulator allocates freely: it is not on the vehicle
      test_support::AllocationCounter a;
      r.drv.step(0);
      allocations += a.count();
      ++steps;
      r.collect();
    }
  };
  const std::size_t before = r.heights.size();
  run(hal::kNsPerS);
  r.emu.corrupt_crcs(2);
  r.emu.truncate_frames(1);
  r.emu.inject_garbage(20);
  r.emu.drop_acks(1);
  run(hal::kNsPerS);
  r.emu.disconnect_for(300 * hal::kNsPerMs);
  run(hal::kNsPerS);
  CHECK(steps == 3000);
  CHECK(r.drv.status().connects == 2);
  CHECK(r.drv.status().commands_sent >= 100);
  CHECK(r.heights.size() - before >= 100);  // it did work while counted
  CHECK(allocations == 0);
}
