#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>

#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

namespace {
std::string ask(hal::posix::PosixSerialPort& port, const std::string& cmd, std::size_t expect) {
  REQUIRE(port.write_all(reinterpret_cast<const std::uint8_t*>(cmd.data()), cmd.size(), hal::kNsPerS).ok());
  std::string got;
  for (int i = 0; i < 50 && got.size() < expect; ++i) {
    std::uint8_t b[256];
    const auto r = port.read(b, sizeof b, 10 * hal::kNsPerMs);
    got.append(reinterpret_cast<const char*>(b), r.bytes);
  }
  return got;
}
}  // namespace

TEST_CASE("the AscTec emulator frames a CTRL_OUT answer byte for byte") {
  hal::sim::AsctecEmulator emu("", [](hal::TimeNs) { return hal::sim::AsctecVehicleState{}; });
  REQUIRE(emu.start() == 0);
  hal::posix::PosixSerialPort port;
  REQUIRE(port.open(emu.path().c_str(), 57600).ok());
  // No command yet: CTRL_OUT is 16 zero bytes. Header, length, descriptor,
  // payload and trailer are checked here; the CRC by the round-trip tests.
  const std::string r = ask(port, std::string(">*>p\x10\x00", 6), 27);
  REQUIRE(r.size() == 27u);
  CHECK(r.substr(0, 6) == std::string(">*>\x10\x00\x11", 6));
  CHECK(r.substr(6, 16) == std::string(16, '\0'));
  CHECK(r.substr(24) == "<#<");
  CHECK(emu.polls() == 1u);
  // Emergency stop: no answer, motors off.
  CHECK(emu.motors_on());
  ask(port, ">*>me", 0);
  for (int i = 0; i < 200 && emu.motors_on(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  CHECK_FALSE(emu.motors_on());
  CHECK(emu.emergency_stops() == 1u);
}

TEST_CASE("the AscTec emulator's thread stops within 100 ms") {
  hal::sim::AsctecEmulator emu("", [](hal::TimeNs) { return hal::sim::AsctecVehicleState{}; });
  REQUIRE(emu.start() == 0);
  const auto t0 = std::chrono::steady_clock::now();
  emu.stop();
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(100));
}

TEST_CASE("an attached AscTec emulator answers a poll on its step over a paced line and unplugs for a while") {
  hal::VirtualClock clock(hal::kNsPerS);
  hal::sim::SerialLink link(clock, "/dev/sim/asctec", 57600);
  hal::TimeNs read_at = 0;
  hal::sim::AsctecEmulator emu("", [&](hal::TimeNs t) {
    read_at = t;
    return hal::sim::AsctecVehicleState{};
  });
  REQUIRE(emu.attach(link.device(), clock.now()) == 0);
  REQUIRE(link.host().open("/dev/sim/asctec", 57600).ok());
  const std::string poll(">*>p\x10\x00", 6);
  REQUIRE(link.host().write_all(reinterpret_cast<const std::uint8_t*>(poll.data()), 6, 0).ok());
  // Six bytes at 57600 baud take 1.04 ms: not all there after one tick.
  clock.advance_by(hal::kNsPerMs);
  emu.step(clock.now());
  CHECK(emu.polls() == 0);
  clock.advance_by(hal::kNsPerMs);
  emu.step(clock.now());
  REQUIRE(emu.polls() == 1);
  CHECK(read_at == clock.now());
  // The 27-byte answer needs 27 byte times (4.7 ms) on the wire.
  std::string got;
  std::uint8_t b[64];
  for (int i = 0; i < 10; ++i) {
    clock.advance_by(hal::kNsPerMs);
    const auto r = link.host().read(b, sizeof b, 0);
    got.append(reinterpret_cast<const char*>(b), r.bytes);
    if (i == 3) CHECK(got.size() < 27u);
  }
  REQUIRE(got.size() == 27u);
  CHECK(got.substr(0, 6) == std::string(">*>\x10\x00\x11", 6));
  CHECK(got.substr(24) == "<#<");

  emu.disconnect_for(30 * hal::kNsPerMs);
  clock.advance_by(hal::kNsPerMs);
  emu.step(clock.now());
  CHECK_FALSE(link.device().plugged());
  CHECK(link.host().read(b, sizeof b, 0).error == hal::SerialError::disconnected);
  for (int i = 0; i < 30; ++i) {
    clock.advance_by(hal::kNsPerMs);
    emu.step(clock.now());
  }
  CHECK(link.device().plugged());
  CHECK(emu.power_ups() == 2);
}
