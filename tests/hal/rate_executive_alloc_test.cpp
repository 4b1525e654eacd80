// Proves that a running executive's loop body does not touch the heap: the
// global allocation functions of this test program count every call
// (tests/support/allocation_counter.hpp), and the count must not move
// between the first cycle and the last.
#include <catch2/catch.hpp>

#include "hal/rate_executive.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/triple_buffer.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/support/allocation_counter.hpp"

TEST_CASE("a running executive with ring and buffer traffic allocates nothing after start-up") {
  struct State {
    double x = 0, y = 0;
    std::uint64_t seq = 0;
  };
  hal::VirtualClock clock;
  hal::RateExecutive exec("alloc", clock, hal::period_from_hz(200));
  hal::SpscRing<State> ring(64);
  hal::TripleBuffer<State> latest;
  test_support::AllocationCounter allocations;
  bool first_seen = false;
  std::size_t at_last_cycle = 0;
  bool last_seen = false;
  constexpr std::uint64_t kCycles = 20'000;
  exec.add_step("produce", [&](const hal::Tick& t) {
    if (t.cycle == 0) {
      allocations.restart();
      first_seen = true;
    }
    ring.try_push(State{1.0 * static_cast<double>(t.cycle), 2.0, t.cycle});
  });
  exec.add_step("consume", [&](const hal::Tick&) {
    State s;
    while (ring.try_pop(s)) latest.write(s);
  });
  exec.add_step("slow-every-100th", [&](const hal::Tick& t) {
    // overruns and resyncs take their own code paths: exercise them too
    if (t.cycle % 100 == 99) clock.advance_by(3 * exec.period());
    if (t.cycle + 1 >= kCycles) {
      at_last_cycle = allocations.count();
      last_seen = true;
    }
  });
  exec.run(kCycles);
  REQUIRE(first_seen);
  REQUIRE(last_seen);
  CHECK(at_last_cycle == 0);
  CHECK(exec.timing().resyncs > 0);
  CHECK(latest.read().seq > 0);
}
