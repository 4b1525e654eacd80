// The codec against the emulator's bytes: two independent readings of the protocol.
#include <catch2/catch.hpp>
#include <vector>

#include "drivers/asctec/asctec_codec.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"

using namespace drivers::asctec;

namespace {
std::vector<AsctecFrame> poll(hal::posix::PosixSerialPort& port, std::uint16_t mask, std::size_t expect) {
  std::uint8_t out[8];
  const std::size_t n = encode_poll(mask, out);
  REQUIRE(port.write_all(out, n, hal::kNsPerS).ok());
  AsctecDecoder d;
  std::vector<AsctecFrame> frames;
  for (int i = 0; i < 100 && frames.size() < expect; ++i) {
    std::uint8_t b[512];
    const auto r = port.read(b, sizeof b, 10 * hal::kNsPerMs);
    for (std::size_t j = 0; j < r.bytes; ++j) {
      for (AsctecEvent e = d.feed(b[j]); e != AsctecEvent::none; e = d.next()) {
        REQUIRE(e != AsctecEvent::error);
        if (e == AsctecEvent::frame) frames.push_back(d.frame());
      }
    }
  }
  return frames;
}
}  // namespace

TEST_CASE("every requested packet comes back in mask order with a CRC the codec accepts") {
  hal::sim::AsctecEmulator emu("", [](hal::TimeNs) { return hal::sim::AsctecVehicleState{}; });
  REQUIRE(emu.start() == 0);
  hal::posix::PosixSerialPort port;
  REQUIRE(port.open(emu.path().c_str(), 57600).ok());
  const auto all = poll(port, kMaskLlStatus | kMaskImuRawData | kMaskImuCalcData | kMaskRcData | kMaskCtrlOut, 5);
  REQUIRE(all.size() == 5u);
  CHECK(all[0].descriptor == kDescLlStatus);
  CHECK(all[0].length == kLlStatusSize);
  CHECK(all[1].descriptor == kDescImuRawData);
  CHECK(all[1].length == kImuRawDataSize);
  CHECK(all[2].descriptor == kDescImuCalcData);
  CHECK(all[2].length == kImuCalcDataSize);
  CHECK(all[3].descriptor == kDescRcData);
  CHECK(all[3].length == kRcDataSize);
  CHECK(all[4].descriptor == kDescCtrlOut);
  CHECK(all[4].length == kCtrlOutSize);
  // A high-byte-only mask (CAM_DATA, which this LL does not have) with RC_DATA in the low byte.
  const auto rc = poll(port, 0x0800 | kMaskRcData, 1);
  REQUIRE(rc.size() == 1u);
  CHECK(rc[0].descriptor == kDescRcData);
  // The default vehicle rests level: +g up after conversion.
  msg::AttitudeSample a;
  msg::ImuSample i;
  msg::HeightSample h;
  REQUIRE(parse_imu_calcdata(all[2].payload.data(), all[2].length, 0, a, i, h));
  CHECK(i.acc_m_s2[2] == Approx(9.80665).margin(1e-3));
  // As the real LL firmware: the calibrated accelerations filled, acc_x/y/z left zero.
  const std::uint8_t* q = all[2].payload.data();
  CHECK(static_cast<std::int16_t>(q[28] | (q[29] << 8)) == -10000);  // acc_z_calib: -1 g
  for (std::size_t off : {30u, 32u, 34u}) {
    INFO("offset " << off);
    CHECK((q[off] | q[off + 1]) == 0);
  }
  // LL_STATUS's cpu_load is the controller's cycles per second.
  msg::BatteryVoltageSample b;
  msg::FlightStateSample s;
  REQUIRE(parse_ll_status(all[0].payload.data(), all[0].length, 0, b, s));
  CHECK(s.cpu_cycles_per_s == 1000);
}

TEST_CASE("a CTRL_INPUT with a wrong checksum is rejected by the LL and not acknowledged") {
  hal::sim::AsctecEmulator emu("", [](hal::TimeNs) { return hal::sim::AsctecVehicleState{}; });
  REQUIRE(emu.start() == 0);
  hal::posix::PosixSerialPort port;
  REQUIRE(port.open(emu.path().c_str(), 57600).ok());
  CtrlInput c;
  c.thrust = 1000;
  c.ctrl = 8;
  std::uint8_t out[20];
  const std::size_t n = encode_ctrl_input(c, out);
  out[n - 1] ^= 0x01;  // break the checksum
  REQUIRE(port.write_all(out, n, hal::kNsPerS).ok());
  encode_ctrl_input(c, out);  // and a good one
  REQUIRE(port.write_all(out, n, hal::kNsPerS).ok());
  AsctecDecoder d;
  int acks = 0;
  for (int i = 0; i < 30 && acks == 0; ++i) {
    std::uint8_t b[64];
    const auto r = port.read(b, sizeof b, 10 * hal::kNsPerMs);
    for (std::size_t j = 0; j < r.bytes; ++j) {
      for (AsctecEvent e = d.feed(b[j]); e != AsctecEvent::none; e = d.next()) acks += e == AsctecEvent::ack ? 1 : 0;
    }
  }
  CHECK(acks == 1);
  CHECK(emu.commands_rejected() == 1u);
  CHECK(emu.commands_accepted() == 1u);
  CHECK(emu.last_command().thrust == 1000);
}
