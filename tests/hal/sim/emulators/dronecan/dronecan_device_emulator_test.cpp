// The DroneCAN emulators' own encoders against protocols.md and hand-worked
// layouts (the driver's codec is checked against these in the node tests).
#include <catch2/catch.hpp>
#include <vector>

#include "hal/sim/emulators/dronecan/dronecan_device_emulator.hpp"
#include "hal/sim/emulators/dronecan/virtual_can_bus.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/support/outcome.hpp"

using test_support::outcome;

namespace emu = hal::sim::emulators::dronecan;

TEST_CASE("emulator half floats: 1.5 = 0x3E00, 5.6 = 0x459A - emulator CRC check value 0x29B1") {
  CHECK(emu::half_from_float_frexp(1.5f) == 0x3E00);
  CHECK(emu::half_from_float_frexp(5.6f) == 0x459A);
  CHECK(emu::half_from_float_frexp(-2.0f) == 0xC000);
  CHECK(emu::half_from_float_frexp(1e6f) == 0x7C00);
  const char* s = "123456789";
  CHECK(emu::crc16_ccitt_false_table(reinterpret_cast<const std::uint8_t*>(s), 9, 0xFFFF) == 0x29B1);
}

namespace {
std::vector<hal::CanFrame> drain(hal::CanBus& b) {
  std::vector<hal::CanFrame> v;
  hal::CanFrame f;
  while (b.receive(f, 0).value_or(false)) v.push_back(f);
  return v;
}
}  // namespace

TEST_CASE("the battery emulator sends NodeStatus and a 6-frame BatteryInfo with the fields where the DSDL puts them") {
  hal::VirtualClock clock(0);
  hal::sim::VirtualCanBus bus("can0", clock);
  auto dev = bus.endpoint(), sniff = bus.endpoint();
  REQUIRE(outcome(sniff->open("can0")) == "ok");
  emu::BatteryState st;
  st.voltage = 1.5f;
  st.status_flags = 0x5A3;
  st.state_of_health_pct = 100;
  st.state_of_charge_pct = 55;
  st.model_name = "PelicanLiPo";  // 11 bytes: 34-byte payload, 36 with the CRC
  emu::BatteryEmulator battery(*dev, clock, "can0", 10, [&](hal::TimeNs) { return st; });
  battery.step();
  const auto frames = drain(*sniff);
  REQUIRE(frames.size() == 7);
  // NodeStatus first: single frame, id from protocols.md's formula (priority 20 here).
  CHECK(frames[0].id == ((20u << 24) | (341u << 8) | 10u));
  CHECK(frames[0].len == 8);
  CHECK(frames[0].data[7] == 0xC0);
  // BatteryInfo: CRC, then temperature, voltage (1.5 = 0x3E00 little-endian) ...
  CHECK(frames[1].id == ((20u << 24) | (1092u << 8) | 10u));
  CHECK(frames[1].data[7] == 0x80);
  CHECK(frames[1].data[4] == 0x00);
  CHECK(frames[1].data[5] == 0x3E);
  // payload byte 14..17 sit at stream bytes 16..19: frame 2 (bytes 14..20), offsets 2..5.
  CHECK(frames[3].data[2] == 0xA3);
  CHECK(frames[3].data[3] == 0xB9);
  CHECK(frames[3].data[4] == 0x1B);
  CHECK(frames[3].data[5] == 0x80);
  CHECK(frames[2].data[7] == 0x20);  // toggles 0,1,0,1,0,1
  CHECK(frames[6].data[frames[6].len - 1] == 0x60);  // end, toggle 1
}

TEST_CASE("emulator faults change exactly what they say on the wire") {
  hal::VirtualClock clock(0);
  hal::sim::VirtualCanBus bus("can0", clock);
  auto dev = bus.endpoint(), sniff = bus.endpoint();
  REQUIRE(outcome(sniff->open("can0")) == "ok");
  emu::RangefinderEmulator range(*dev, clock, "can0", 11, [](hal::TimeNs) { return emu::RangeState{}; });
  range.step();
  const auto clean = drain(*sniff);
  REQUIRE(clean.size() == 4);  // NodeStatus + 3 frames
  const auto next = [&] {
    clock.advance_by(50 * hal::kNsPerMs);
    range.step();
    return drain(*sniff);
  };
  SECTION("lose_frame drops the middle frame") {
    range.inject(emu::Fault::lose_frame);
    const auto f = next();
    REQUIRE(f.size() == 2);
    CHECK((f[0].data[7] & 0x80) != 0);
    CHECK((f[1].data[f[1].len - 1] & 0x40) != 0);
  }
  SECTION("wrong_toggle flips the toggle of the second frame") {
    range.inject(emu::Fault::wrong_toggle);
    const auto f = next();
    REQUIRE(f.size() == 3);
    CHECK((f[1].data[7] & 0x20) == 0);
  }
  SECTION("corrupt_crc changes the CRC bytes and nothing else") {
    range.inject(emu::Fault::corrupt_crc);
    const auto f = next();
    REQUIRE(f.size() == 3);
    CHECK(f[0].data[1] != clean[1].data[1]);
    CHECK(f[0].data[2] == clean[1].data[2]);
  }
  SECTION("late_frame holds the last frame back by the set delay") {
    range.set_late_by(120 * hal::kNsPerMs);
    range.inject(emu::Fault::late_frame);
    CHECK(next().size() == 2);
    const auto f = next();  // +50 ms: the next transfer only
    CHECK(f.size() == 3);
    next();
    const auto g = next();  // +200 ms: the held frame (due at +170 ms), then the next transfer
    REQUIRE(g.size() == 4);
    CHECK((g[0].data[g[0].len - 1] & 0x1F) == 1);  // the late frame of transfer 1
  }
  SECTION("stall silences the device; disconnect closes its endpoint") {
    range.set_stalled(true);
    CHECK(next().empty());
    range.set_stalled(false);
    CHECK(next().size() == 4);  // it speaks at once: NodeStatus and the message
    range.set_disconnected(true);
    CHECK_FALSE(dev->is_open());
    CHECK(next().empty());
  }
}
