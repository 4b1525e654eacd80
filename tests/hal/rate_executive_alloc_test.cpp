// Proves that a running executive's loop body does not touch the heap: the
// global allocation functions of this test program count every call, and the
// count must not move between the first cycle and the last.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "hal/rate_executive.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/triple_buffer.hpp"
#include "hal/virtual_clock.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

TEST_CASE("the allocation counter sees allocations (the proof below is not vacuous)") {
  const long before = g_allocations.load();
  int* volatile p = new int(3);  // volatile: the compiler may not elide the pair
  delete p;
  CHECK(g_allocations.load() == before + 1);
}

TEST_CASE("a running executive with ring and buffer traffic allocates nothing after start-up") {
  struct State {
    double x = 0, y = 0;
    std::uint64_t seq = 0;
  };
  hal::VirtualClock clock;
  hal::RateExecutive exec("alloc", clock, hal::period_from_hz(200));
  hal::SpscRing<State> ring(64);
  hal::TripleBuffer<State> latest;
  long at_first_cycle = -1;
  long at_last_cycle = -1;
  constexpr std::uint64_t kCycles = 20'000;
  exec.add_step("produce", [&](const hal::Tick& t) {
    if (t.cycle == 0) at_first_cycle = g_allocations.load();
    ring.try_push(State{1.0 * static_cast<double>(t.cycle), 2.0, t.cycle});
  });
  exec.add_step("consume", [&](const hal::Tick&) {
    State s;
    while (ring.try_pop(s)) latest.write(s);
  });
  exec.add_step("slow-every-100th", [&](const hal::Tick& t) {
    // overruns and resyncs take their own code paths: exercise them too
    if (t.cycle % 100 == 99) clock.advance_by(3 * exec.period());
    if (t.cycle + 1 >= kCycles) at_last_cycle = g_allocations.load();
  });
  exec.run(kCycles);
  REQUIRE(at_first_cycle >= 0);
  REQUIRE(at_last_cycle >= 0);
  CHECK(at_last_cycle == at_first_cycle);
  CHECK(exec.timing().resyncs > 0);
  CHECK(latest.read().seq > 0);
}
