// The simulation's schedule: deadline order, ties in the order added, the
// clock at each deadline, early stop.
#include <catch2/catch.hpp>

#include <chrono>
#include <string>
#include <vector>

#include "hal/lockstep_schedule.hpp"

using namespace hal;

TEST_CASE("lockstep schedule: tasks of different rates run in deadline order, ties in the order added") {
  VirtualClock clock(0);
  LockstepSchedule s(clock);
  std::vector<std::string> order;
  std::vector<TimeNs> when;
  s.add("fast", 5 * kNsPerMs, [&](const Tick& t) {
    order.push_back("fast");
    when.push_back(t.now);
  });
  s.add("slow", 10 * kNsPerMs, [&](const Tick& t) {
    order.push_back("slow");
    when.push_back(t.now);
  });
  s.run_until(20 * kNsPerMs);
  const std::vector<std::string> expected{"fast", "slow", "fast", "fast", "slow", "fast", "fast", "slow"};
  CHECK(order == expected);
  const std::vector<TimeNs> times{0, 0, 5'000'000, 10'000'000, 10'000'000, 15'000'000, 20'000'000, 20'000'000};
  CHECK(when == times);
  CHECK(clock.now() == 20 * kNsPerMs);
  CHECK(s.cycles(0) == 5);
  CHECK(s.cycles(1) == 3);
}

TEST_CASE("lockstep schedule: the tick gives the cycle and its deadline, and a later first deadline is kept") {
  VirtualClock clock(1000);
  LockstepSchedule s(clock);
  std::vector<Tick> ticks;
  s.add("late-start", 100, [&](const Tick& t) { ticks.push_back(t); }, 1250);
  s.run_until(1500);
  REQUIRE(ticks.size() == 3);
  CHECK(ticks[0].cycle == 0);
  CHECK(ticks[0].deadline == 1250);
  CHECK(ticks[2].cycle == 2);
  CHECK(ticks[2].deadline == 1450);
  CHECK(ticks[2].now == 1450);
  CHECK(clock.now() == 1500);
}

TEST_CASE("lockstep schedule: a task can stop the run at its own deadline, and the run goes on from there") {
  VirtualClock clock(0);
  LockstepSchedule s(clock);
  int n = 0;
  s.add("counter", 10, [&](const Tick&) {
    if (++n == 4) s.request_stop();
  });
  s.run_until(1000);
  CHECK(n == 4);
  CHECK(s.stopped());
  CHECK(clock.now() == 30);
  s.run_until(60);
  CHECK(n == 7);
  CHECK(clock.now() == 60);
}

TEST_CASE("lockstep schedule: each task's wall time per run is measured, the slow task's above the fast one's") {
  VirtualClock clock(0);
  LockstepSchedule s(clock);
  volatile double sink = 0;
  s.add("cheap", 10, [&](const Tick&) { sink = sink + 1.0; });
  s.add("busy", 10, [&](const Tick&) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(200);
    while (std::chrono::steady_clock::now() < until) sink = sink + 1.0;
  });
  s.run_until(90);
  REQUIRE(s.wall_time(0).count() == 10);
  REQUIRE(s.wall_time(1).count() == 10);
  CHECK(s.wall_time(1).percentile(0.5) >= 200'000);
  CHECK(s.wall_time(1).max() >= s.wall_time(1).percentile(0.99));
  CHECK(s.wall_time(0).percentile(0.5) < s.wall_time(1).percentile(0.5));
}
