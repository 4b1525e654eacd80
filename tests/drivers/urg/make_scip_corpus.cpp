// Writes fuzz seeds for fuzz_scip_codec from the URG emulator's own bytes:
//   make_scip_corpus <dir>
// Each seed is what the driver would read after sending some commands, with
// and without faults.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"

namespace {
std::string capture(hal::sim::UrgEmulator& emu, const std::string& commands, int ms,
                    const std::function<void()>& fault = {}) {
  hal::posix::PosixSerialPort port;
  if (!port.open(emu.path().c_str(), 115200).ok()) return {};
  port.write_all(reinterpret_cast<const std::uint8_t*>(commands.data()), commands.size(), hal::kNsPerS);
  if (fault) fault();
  std::string got;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < end) {
    std::uint8_t b[512];
    const auto r = port.read(b, sizeof b, 10 * hal::kNsPerMs);
    got.append(reinterpret_cast<const char*>(b), r.bytes);
  }
  const std::string quiet = "QT\n";
  port.write_all(reinterpret_cast<const std::uint8_t*>(quiet.data()), quiet.size(), hal::kNsPerS);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  return got;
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
  hal::sim::UrgEmulator emu({}, [](std::uint64_t k, std::uint16_t* v, std::size_t n) {
    for (std::size_t s = 0; s < n; ++s) v[s] = static_cast<std::uint16_t>(s % 50 == 0 ? s % 20 : 300 + (s * 7 + k) % 5000);
  });
  if (emu.start() != 0) return 1;
  save(dir, "handshake", capture(emu, "SCIP2.0\nVV\nPP\nII\nBM\n", 100));
  save(dir, "md_small", capture(emu, "MD0044014001001\n", 250));  // one scan of 97 steps
  save(dir, "md_full", capture(emu, "MD0044072501001\n", 250));
  save(dir, "ms_cluster", capture(emu, "MS0000076803001\n", 250));
  save(dir, "bad_sums", capture(emu, "MD0044014001002\n", 350, [&] { emu.corrupt_sums(2); }));
  save(dir, "cut_line", capture(emu, "MD0044014001002\n", 350, [&] { emu.truncate_scans(1); }));
  save(dir, "garbage", capture(emu, "MD0044014001001\n", 250, [&] { emu.inject_garbage(30); }));
  save(dir, "refusals", capture(emu, "MD9999000001000\nXX\nGD0044005001\n", 100));
  emu.stop();
  return 0;
}
