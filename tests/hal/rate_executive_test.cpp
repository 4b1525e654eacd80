#include "hal/rate_executive.hpp"

#include <catch2/catch.hpp>
#include <thread>
#include <vector>

#include "hal/posix/monotonic_clock.hpp"
#include "hal/virtual_clock.hpp"

using hal::kNsPerMs;

TEST_CASE("executive runs its steps in order on exact deadlines under a virtual clock") {
  hal::VirtualClock clock(1'000);
  hal::RateExecutive exec("test", clock, hal::period_from_hz(200));
  std::vector<int> order;
  std::vector<hal::TimeNs> starts;
  exec.add_step("a", [&](const hal::Tick& t) {
    order.push_back(1);
    starts.push_back(t.now);
  });
  exec.add_step("b", [&](const hal::Tick&) { order.push_back(2); });
  exec.run(4);
  CHECK(order == std::vector<int>{1, 2, 1, 2, 1, 2, 1, 2});
  CHECK(starts == std::vector<hal::TimeNs>{1'000, 1'000 + 5 * kNsPerMs, 1'000 + 10 * kNsPerMs, 1'000 + 15 * kNsPerMs});
  CHECK(exec.timing().cycles == 4);
  CHECK(exec.timing().overruns == 0);
  CHECK(exec.timing().lateness.max() == 0);
}

TEST_CASE("executive under a virtual clock is deterministic run to run") {
  auto run_once = [] {
    hal::VirtualClock clock;
    hal::RateExecutive exec("det", clock, 3 * kNsPerMs);
    std::vector<hal::TimeNs> seen;
    exec.add_step("work", [&](const hal::Tick& t) {
      seen.push_back(t.now);
      if (t.cycle % 5 == 4) clock.advance_by(7 * kNsPerMs);  // a slow cycle: simulated work
    });
    exec.run(50);
    return std::make_pair(seen, exec.timing().overruns);
  };
  const auto a = run_once();
  const auto b = run_once();
  CHECK(a.first == b.first);
  CHECK(a.second == b.second);
  // Each slow cycle (cycle % 5 == 4) overruns and skips one cycle, so after the
  // first one every fourth run is slow: runs 5, 9, ..., 49 of 50 -> 12 overruns.
  CHECK(a.second == 12);
}

TEST_CASE("executive counts an overrun when steps end after the next deadline") {
  hal::VirtualClock clock;
  hal::RateExecutive exec("overrun", clock, 10 * kNsPerMs);
  exec.add_step("slow", [&](const hal::Tick& t) {
    if (t.cycle == 2) clock.advance_by(15 * kNsPerMs);  // 5 ms into the next period
  });
  exec.run(6);
  CHECK(exec.timing().overruns == 1);
  CHECK(exec.timing().resyncs == 0);  // less than a period behind: catch up, no resync
  CHECK(exec.timing().lateness.max() == 5 * kNsPerMs);
  CHECK(exec.timing().exec.max() == 15 * kNsPerMs);
  CHECK(exec.step_timing()[0].name == "slow");
  CHECK(exec.step_timing()[0].exec.max() == 15 * kNsPerMs);
}

TEST_CASE("executive resynchronises after falling more than a period behind instead of bursting") {
  hal::VirtualClock clock;
  hal::RateExecutive exec("resync", clock, 10 * kNsPerMs);
  std::vector<hal::TimeNs> starts;
  std::vector<std::uint64_t> cycles;
  exec.add_step("stall", [&](const hal::Tick& t) {
    starts.push_back(t.now);
    cycles.push_back(t.cycle);
    if (t.cycle == 1) clock.advance_by(45 * kNsPerMs);  // a 45 ms stall
  });
  exec.run(5);
  // Cycle 1 starts at 10 ms and ends at 55 ms. Deadlines 20..50 are missed:
  // 20, 30 and 40 are skipped, 50 runs at once (5 ms late), then 60, 70 on time.
  CHECK(starts == std::vector<hal::TimeNs>{0, 10 * kNsPerMs, 55 * kNsPerMs, 60 * kNsPerMs, 70 * kNsPerMs});
  CHECK(cycles == std::vector<std::uint64_t>{0, 1, 5, 6, 7});
  CHECK(exec.timing().resyncs == 1);
  CHECK(exec.timing().skipped == 3);
  CHECK(exec.timing().overruns == 1);
}

TEST_CASE("executive stops when a step asks it to") {
  hal::VirtualClock clock;
  hal::RateExecutive exec("stop", clock, kNsPerMs);
  exec.add_step("stopper", [&](const hal::Tick& t) {
    if (t.cycle == 9) exec.request_stop();
  });
  exec.run();
  CHECK(exec.timing().cycles == 10);
}

TEST_CASE("executive refuses a bad period, an empty step and steps added while running") {
  hal::VirtualClock clock;
  CHECK_THROWS_AS(hal::RateExecutive("bad", clock, 0), std::invalid_argument);
  hal::RateExecutive exec("x", clock, kNsPerMs);
  CHECK_THROWS_AS(exec.add_step("empty", {}), std::invalid_argument);
  bool threw = false;
  exec.add_step("adder", [&](const hal::Tick&) {
    try {
      exec.add_step("late", [](const hal::Tick&) {});
    } catch (const std::logic_error&) {
      threw = true;
    }
  });
  exec.run(1);
  CHECK(threw);
  CHECK(exec.step_count() == 1);
}

TEST_CASE("executive on the monotonic clock wakes on an absolute grid, never early, and stops from another thread") {
  hal::posix::MonotonicClock clock;
  constexpr hal::TimeNs kPeriod = 5 * kNsPerMs;
  hal::RateExecutive exec("real", clock, kPeriod);
  std::vector<hal::Tick> ticks;
  ticks.reserve(1000);
  exec.add_step("record", [&](const hal::Tick& t) { ticks.push_back(t); });
  std::thread runner([&] { exec.run(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  exec.request_stop();
  runner.join();
  REQUIRE(ticks.size() >= 2);
  // No timing bound (the machine may be loaded): the properties that make the
  // rate exact are structural. Every deadline is on the grid start + k * period
  // (relative sleeps would drift off it), each cycle starts at or after its
  // deadline (never early), and the cycle number counts whole periods.
  const hal::TimeNs start = ticks.front().deadline;
  for (const hal::Tick& t : ticks) {
    CHECK(t.deadline == start + static_cast<hal::TimeNs>(t.cycle) * kPeriod);
    CHECK(t.now >= t.deadline);
  }
  for (std::size_t i = 1; i < ticks.size(); ++i) CHECK(ticks[i].cycle > ticks[i - 1].cycle);
  CHECK(exec.timing().cycles == ticks.size());
}
