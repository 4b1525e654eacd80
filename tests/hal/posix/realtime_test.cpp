#include "hal/posix/realtime.hpp"

#include <catch2/catch.hpp>
#include <string>
#include <thread>
#include <vector>

TEST_CASE("real-time set-up reports a refused step once per process and goes on without it") {
  std::vector<std::string> lines;
  auto sink = [&](std::string_view l) { lines.emplace_back(l); };
  hal::posix::RealtimeConfig config;
  config.cpu = 1000;                // no such CPU: pthread_setaffinity_np refuses (EINVAL)
  config.fifo_priority = 1000;      // outside 1..99: refused whatever our privileges
  config.prefault_stack = 64 * 1024;
  const auto first = hal::posix::configure_realtime_thread(config, sink);
  CHECK_FALSE(first.affinity);
  CHECK_FALSE(first.fifo);
  CHECK(first.stack_prefaulted);  // the steps after a refusal still ran
  REQUIRE(lines.size() == 2);
  CHECK(lines[0].find("CPU affinity 1000 refused") == 0);
  CHECK(lines[1].find("SCHED_FIFO 1000 refused") == 0);

  // Another thread asking for the same: refused again, but not reported again.
  std::thread other([&] {
    const auto again = hal::posix::configure_realtime_thread(config, sink);
    CHECK_FALSE(again.fifo);
  });
  other.join();
  CHECK(lines.size() == 2);
}

TEST_CASE("real-time set-up with nothing asked changes nothing and reports nothing") {
  int calls = 0;
  const auto r = hal::posix::configure_realtime_thread({}, [&](std::string_view) { ++calls; });
  CHECK_FALSE(r.fifo);
  CHECK_FALSE(r.affinity);
  CHECK_FALSE(r.memory_locked);
  CHECK_FALSE(r.stack_prefaulted);
  CHECK(calls == 0);
}
