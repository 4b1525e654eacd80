// A fixed-rate loop whose step throws stops running, says which loop failed
// and why, and still joins: no std::terminate (the flight image then stops
// as on a signal, onboard_main.cpp).
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "firmware/loop_thread.hpp"
#include "hal/kit/thread_guard.hpp"
#include "hal/posix/monotonic_clock.hpp"

TEST_CASE("a loop whose step throws stops and names itself in the failure and joins") {
  hal::kit::clear_thread_failures();
  hal::posix::MonotonicClock clock;
  firmware::LoopThread loop("estimation", clock, 200.0, hal::posix::RealtimeConfig{});
  std::atomic<int> cycles{0};
  loop.executive().add_step("fuse", [&](const hal::Tick&) {
    if (cycles.fetch_add(1) == 10) throw std::out_of_range("ring index 300 of 256");
  });
  loop.start();
  for (int i = 0; i < 5000 && !loop.failed(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  REQUIRE(loop.failed());
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  CHECK(cycles.load() == 11);  // no cycle after the one that threw
  hal::kit::ThreadFailure f;
  REQUIRE(hal::kit::first_thread_failure(f));
  CHECK(std::string(f.thread) == "estimation loop");
  CHECK(std::string(f.what) == "ring index 300 of 256");
  CHECK(hal::kit::thread_failures() == 1);
  loop.stop_and_join();
  hal::kit::clear_thread_failures();
}

TEST_CASE("a loop whose steps do not throw runs until stopped and is no failure") {
  hal::kit::clear_thread_failures();
  hal::posix::MonotonicClock clock;
  firmware::LoopThread loop("control", clock, 200.0, hal::posix::RealtimeConfig{});
  std::atomic<int> cycles{0};
  loop.executive().add_step("flight", [&](const hal::Tick&) { cycles.fetch_add(1); });
  loop.start();
  for (int i = 0; i < 5000 && cycles.load() < 5; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  loop.stop_and_join();
  CHECK(cycles.load() >= 5);
  CHECK_FALSE(loop.failed());
  CHECK(hal::kit::thread_failures() == 0);
}
