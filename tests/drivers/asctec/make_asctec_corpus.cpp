// Writes fuzz seeds for fuzz_asctec_codec from the AscTec emulator's bytes:
//   make_asctec_corpus <dir>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include "drivers/asctec/asctec_codec.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"

using namespace drivers::asctec;

namespace {
std::string capture(hal::sim::AsctecEmulator& emu, const std::basic_string<std::uint8_t>& commands,
                    const std::function<void()>& fault = {}) {
  hal::posix::PosixSerialPort port;
  if (!port.open(emu.path().c_str(), 57600).ok()) return {};
  if (fault) fault();
  port.write_all(commands.data(), commands.size(), hal::kNsPerS);
  std::string got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(80);
  while (std::chrono::steady_clock::now() < end) {
    std::uint8_t b[512];
    const auto r = port.read(b, sizeof b, 10 * hal::kNsPerMs);
    got.append(reinterpret_cast<const char*>(b), r.bytes);
  }
  return got;
}
std::basic_string<std::uint8_t> poll(std::uint16_t mask) {
  std::uint8_t b[8];
  return {b, encode_poll(mask, b)};
}
void save(const std::string& dir, const std::string& name, const std::string& bytes) {
  std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
  std::printf("%s/%s: %zu bytes\n", dir.c_str(), name.c_str(), bytes.size());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus dir>\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  hal::sim::AsctecEmulator emu("", [](hal::TimeNs) {
    hal::sim::AsctecVehicleState s;
    s.roll_rad = 0.05;
    s.pitch_rad = -0.1;
    s.yaw_rad = 2.0;
    s.height_m = 1.5;
    return s;
  });
  if (emu.start() != 0) return 1;
  save(dir, "all_packets", capture(emu, poll(0x001F)));
  save(dir, "calcdata", capture(emu, poll(kMaskImuCalcData)));
  save(dir, "status_rc", capture(emu, poll(kMaskLlStatus | kMaskRcData)));
  std::uint8_t c[20];
  CtrlInput ci;
  ci.thrust = 2000;
  ci.ctrl = 0x0F;
  const std::basic_string<std::uint8_t> cmd(c, encode_ctrl_input(ci, c));
  save(dir, "ack_and_status", capture(emu, cmd + poll(kMaskLlStatus)));
  save(dir, "bad_crc", capture(emu, poll(kMaskLlStatus | kMaskCtrlOut), [&] { emu.corrupt_crcs(1); }));
  save(dir, "cut_frame", capture(emu, poll(kMaskLlStatus | kMaskRcData), [&] { emu.truncate_frames(1); }));
  save(dir, "garbage", capture(emu, poll(kMaskRcData), [&] { emu.inject_garbage(20); }));
  save(dir, "wrong_reply", capture(emu, poll(kMaskLlStatus), [&] { emu.wrong_replies(1); }));
  emu.stop();
  return 0;
}
