#include <catch2/catch.hpp>
#include <chrono>
#include <string>

#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"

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
