#include <catch2/catch.hpp>
#include <chrono>
#include <string>

#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

namespace {
std::string exchange(hal::posix::PosixSerialPort& port, const std::string& cmd, std::size_t expect_bytes) {
  REQUIRE(port.write_all(reinterpret_cast<const std::uint8_t*>(cmd.data()), cmd.size(), hal::kNsPerS).ok());
  std::string got;
  for (int i = 0; i < 100 && got.size() < expect_bytes; ++i) {
    std::uint8_t b[256];
    const auto r = port.read(b, sizeof b, 10 * hal::kNsPerMs);
    got.append(reinterpret_cast<const char*>(b), r.bytes);
  }
  return got;
}
}  // namespace

TEST_CASE("the URG emulator answers byte for byte as SCIP 2.0 specifies") {
  hal::sim::UrgEmulator emu({}, [](std::uint64_t, std::uint16_t* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) v[i] = 1234;
  });
  REQUIRE(emu.start() == 0);
  hal::posix::PosixSerialPort port;
  REQUIRE(port.open(emu.path().c_str(), 115200).ok());
  CHECK(exchange(port, "SCIP2.0\n", 13) == "SCIP2.0\n0Ee\n\n");
  CHECK(exchange(port, "BM\n", 8) == "BM\n00P\n\n");
  CHECK(exchange(port, "BM\n", 8) == "BM\n02R\n\n");  // already on
  CHECK(exchange(port, "QT\n", 8) == "QT\n00P\n\n");
  // A single scan of two steps at 1234 mm: "0CB" each (3-char encoding).
  CHECK(exchange(port, "BM\n", 8) == "BM\n00P\n\n");
  const std::string gd = exchange(port, "GD0044004501\n", 13 + 4 + 6 + 8 + 1);
  REQUIRE(gd.size() == 32u);
  CHECK(gd.substr(0, 17) == "GD0044004501\n00P\n");
  CHECK(gd.substr(23) == "0CB0CBZ\n\n");  // sum: (48+67+66)*2 = 362; 362 & 63 = 42; 42 + 0x30 = 'Z'
}

TEST_CASE("the URG emulator's thread stops within 100 ms") {
  hal::sim::UrgEmulator emu({}, [](std::uint64_t, std::uint16_t*, std::size_t) {});
  REQUIRE(emu.start() == 0);
  const auto t0 = std::chrono::steady_clock::now();
  emu.stop();
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(100));
}

namespace {
// Lockstep: host port of a SerialLink, one emulator step per exchange.
std::string lockstep_exchange(hal::VirtualClock& clock, hal::sim::SerialLink& link, hal::sim::UrgEmulator& emu,
                              const std::string& cmd) {
  REQUIRE(link.host().write_all(reinterpret_cast<const std::uint8_t*>(cmd.data()), cmd.size(), 0).ok());
  std::uint8_t b[256];
  CHECK(link.host().read(b, sizeof b, 0).error == hal::SerialError::timeout);  // nothing before it steps
  clock.advance_by(hal::kNsPerMs);
  emu.step(clock.now());
  const auto r = link.host().read(b, sizeof b, 0);
  return std::string(reinterpret_cast<const char*>(b), r.bytes);
}
}  // namespace

TEST_CASE("an attached URG emulator answers on its step, streams on the virtual clock and unplugs for a while") {
  hal::VirtualClock clock(hal::kNsPerS);
  hal::sim::SerialLink link(clock, "/dev/sim/urg");
  hal::sim::UrgEmulator emu({}, [](std::uint64_t, std::uint16_t* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) v[i] = 1234;
  });
  REQUIRE(emu.attach(link.device(), clock.now()) == 0);
  CHECK(emu.start() == 0);  // attached: no pty, no thread
  REQUIRE(link.host().open("/dev/sim/urg", 115200).ok());
  CHECK(lockstep_exchange(clock, link, emu, "SCIP2.0\n") == "SCIP2.0\n0Ee\n\n");
  CHECK(lockstep_exchange(clock, link, emu, "MD0044004501000\n") == "MD0044004501000\n00P\n\n");
  CHECK(emu.streaming());
  // The first scan one revolution (100 ms) after the MD, not a tick before.
  for (int i = 0; i < 99; ++i) {
    clock.advance_by(hal::kNsPerMs);
    emu.step(clock.now());
  }
  CHECK(emu.scans_sent() == 0);
  clock.advance_by(hal::kNsPerMs);
  emu.step(clock.now());
  REQUIRE(emu.scans_sent() == 1);
  const auto times = emu.scan_times();
  REQUIRE(times.size() == 1);
  CHECK(times[0].second == clock.now());
  CHECK(times[0].first == 102);  // sensor milliseconds since it powered up at attach()

  emu.disconnect_for(50 * hal::kNsPerMs);
  clock.advance_by(hal::kNsPerMs);
  emu.step(clock.now());
  CHECK_FALSE(link.device().plugged());
  std::uint8_t b[8];
  CHECK(link.host().read(b, sizeof b, 0).error == hal::SerialError::disconnected);
  for (int i = 0; i < 49; ++i) {
    clock.advance_by(hal::kNsPerMs);
    emu.step(clock.now());
  }
  CHECK_FALSE(link.device().plugged());
  clock.advance_by(hal::kNsPerMs);
  emu.step(clock.now());
  CHECK(link.device().plugged());
  CHECK(emu.power_ups() == 2);
  CHECK_FALSE(emu.streaming());  // power-cycled
}
