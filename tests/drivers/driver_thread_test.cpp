#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include "drivers/driver_thread.hpp"

namespace {
// Waits (a bounded while) until the thread has made `n` more steps.
bool wait_steps(const std::atomic<int>& steps, int n) {
  const int target = steps.load() + n;
  for (int i = 0; i < 5000 && steps.load() < target; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return steps.load() >= target;
}
}  // namespace

TEST_CASE("a driver thread steps until stopped and can be started again") {
  drivers::DriverThread t;
  std::atomic<int> steps{0};
  CHECK_FALSE(t.running());
  t.start([&] { steps.fetch_add(1); });
  CHECK(t.running());
  REQUIRE(wait_steps(steps, 3));
  t.stop();
  CHECK_FALSE(t.running());
  const int after_stop = steps.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  CHECK(steps.load() == after_stop);  // joined: no step runs after stop()
  t.start([&] { steps.fetch_add(1); });
  REQUIRE(wait_steps(steps, 3));
  t.stop();
  t.stop();  // a second stop does nothing
  CHECK_FALSE(t.running());
}

TEST_CASE("starting a running driver thread keeps the step it has") {
  drivers::DriverThread t;
  std::atomic<int> first{0};
  std::atomic<int> second{0};
  t.start([&] { first.fetch_add(1); });
  t.start([&] { second.fetch_add(1); });
  REQUIRE(wait_steps(first, 3));
  t.stop();
  CHECK(second.load() == 0);
}

TEST_CASE("a driver thread is joined when it is destroyed") {
  std::atomic<int> steps{0};
  {
    drivers::DriverThread t;
    t.start([&] { steps.fetch_add(1); });
    REQUIRE(wait_steps(steps, 1));
  }
  const int after = steps.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  CHECK(steps.load() == after);
}

TEST_CASE("a driver thread whose step throws ends without terminating and names itself in the failure") {
  hal::kit::clear_thread_failures();
  drivers::DriverThread t;
  std::atomic<int> steps{0};
  t.start(
      [&] {
        if (steps.fetch_add(1) == 4) throw std::runtime_error("frame of 9000 bytes");
      },
      "urg driver");
  for (int i = 0; i < 5000 && !t.failed(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  REQUIRE(t.failed());
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  CHECK(steps.load() == 5);  // no step after the one that threw
  CHECK(hal::kit::thread_failures() == 1);
  hal::kit::ThreadFailure f;
  REQUIRE(hal::kit::first_thread_failure(f));
  CHECK(std::string(f.thread) == "urg driver");
  CHECK(std::string(f.what) == "frame of 9000 bytes");
  t.stop();  // joins the ended thread
  CHECK_FALSE(t.running());
  t.start([&] { steps.fetch_add(1); });  // a new start clears failed()
  CHECK_FALSE(t.failed());
  REQUIRE(wait_steps(steps, 3));
  t.stop();
  hal::kit::clear_thread_failures();
}
