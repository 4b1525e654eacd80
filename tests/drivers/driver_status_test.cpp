#include <catch2/catch.hpp>
#include <cstring>
#include <string>

#include "drivers/driver_status.hpp"

namespace {
enum class Why : std::uint8_t { late = 0, broken, count };
const char* name_of(Why w) { return w == Why::late ? "late" : "broken"; }
}  // namespace

TEST_CASE("reason counters count by reason, mirror a codec and fill a snapshot with names") {
  drivers::ReasonCounters<Why> c;
  c.count(Why::broken);
  c.count(Why::broken, 2);
  CHECK(c[Why::late] == 0);
  CHECK(c[Why::broken] == 3);
  c.mirror(std::array<std::uint64_t, 2>{7, 1});
  CHECK(c.snapshot() == std::array<std::uint32_t, 2>{7, 1});

  drivers::DriverStatus s;
  c.fill(s.faults, s.fault_count, name_of);
  REQUIRE(s.fault_count == 2);
  CHECK(s.faults[0].name == "late");
  CHECK(s.fault("late") == 7);
  CHECK(s.fault("broken") == 1);
  CHECK(s.fault("absent") == 0);
  CHECK(s.total_faults() == 8);
}

TEST_CASE("a rate meter reports messages per second over its window") {
  drivers::RateMeter m(hal::kNsPerS);
  CHECK(m.rate_hz() == 0.0);
  m.update(0, 100);
  m.update(500 * hal::kNsPerMs, 105);  // inside the window: no new figure
  CHECK(m.rate_hz() == 0.0);
  m.update(hal::kNsPerS, 110);
  CHECK(m.rate_hz() == Approx(10.0));
  m.update(3 * hal::kNsPerS, 150);  // 40 over 2 s
  CHECK(m.rate_hz() == Approx(20.0));
  m.reset();
  CHECK(m.rate_hz() == 0.0);
}

TEST_CASE("a status line names the driver, its state and only the non-zero reasons") {
  drivers::DriverStatus s;
  s.driver = "urg";
  s.state = "streaming";
  s.connected = true;
  s.connects = 2;
  s.published = 412;
  s.rate_hz = 10.0;
  s.faults[0] = {"scan stall", 1};
  s.faults[1] = {"ring full", 0};
  s.fault_count = 2;
  s.codec_errors[0] = {"bad data sum", 3};
  s.codec_error_count = 1;
  char line[256];
  const std::size_t n = drivers::format_status(s, line, sizeof line);
  CHECK(n == std::strlen(line));
  CHECK(std::string(line) ==
        "urg streaming up connects 2 published 412 (10.0/s) faults 1 [scan stall 1] codec 3 [bad data sum 3]");

  char tiny[12];
  const std::size_t m = drivers::format_status(s, tiny, sizeof tiny);
  CHECK(m == sizeof tiny - 1);
  CHECK(std::string(tiny) == "urg streami");
}

TEST_CASE("named 64-bit counters append to a snapshot's list after what is there") {
  std::atomic<std::uint64_t> lost{4}, late{0};
  drivers::DriverStatus s;
  s.faults[0] = {"first", 1};
  s.fault_count = 1;
  drivers::fill_counts(s.faults, s.fault_count, {{"lost", &lost}, {"late", &late}});
  REQUIRE(s.fault_count == 3);
  CHECK(s.faults[1].name == "lost");
  CHECK(s.fault("lost") == 4);
  CHECK(s.fault("late") == 0);
  CHECK(s.total_faults() == 5);
}
