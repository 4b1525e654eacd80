// Writes the seed corpus of fuzz_dronecan from the emulators: the frames a
// battery and a rangefinder put on the virtual bus (clean and with each
// fault), and their payloads alone.
//   make_dronecan_seeds <folder>
#include <cstdio>
#include <fstream>
#include <string>

#include "hal/sim/emulators/dronecan/dronecan_device_emulator.hpp"
#include "hal/sim/emulators/dronecan/virtual_can_bus.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/drivers/dronecan/fuzz_input.hpp"

namespace emu = hal::sim::emulators::dronecan;

namespace {

void write(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> record(int fault) {
  hal::VirtualClock clock(0);
  hal::sim::VirtualCanBus bus("can0", clock);
  auto a = bus.endpoint(), b = bus.endpoint(), sniff = bus.endpoint();
  (void)sniff->open("can0");
  emu::BatteryEmulator battery(*a, clock, "can0", 20, [](hal::TimeNs) { return emu::BatteryState{}; });
  emu::RangefinderEmulator range(*b, clock, "can0", 21, [](hal::TimeNs) { return emu::RangeState{}; });
  if (fault >= 0) {
    battery.inject(static_cast<emu::Fault>(fault));
    range.inject(static_cast<emu::Fault>(fault));
  }
  range.set_late_by(120 * hal::kNsPerMs);
  std::vector<std::uint8_t> out{0};
  hal::TimeNs last = 0;
  for (int i = 0; i < 6; ++i) {  // 300 ms
    battery.step();
    range.step();
    hal::CanFrame f;
    while (sniff->receive(f, 0).value_or(false)) {
      fuzz_dronecan::append_frame(out, f, static_cast<std::uint8_t>((f.timestamp - last) / hal::kNsPerMs));
      last = f.timestamp;
    }
    clock.advance_by(50 * hal::kNsPerMs);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_dronecan_seeds <folder>\n");
    return 2;
  }
  const std::string dir = argv[1];
  write(dir + "/frames_clean", record(-1));
  const char* names[] = {"frames_bad_crc", "frames_bad_toggle", "frames_lost", "frames_late", "frames_repeat_tid"};
  for (int i = 0; i < 5; ++i) write(dir + "/" + names[i], record(i));
  // Payloads alone (mode byte 1), cut from the clean stream's first transfers.
  const std::vector<std::uint8_t> node_status{1, 0x05, 0, 0, 0, 0x40, 0x34, 0x12};
  write(dir + "/payload_node_status", node_status);
  const std::vector<std::uint8_t> range{1, 0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x09,
                                        0xE8, 0x0D, 0x00, 0x3E, 0x11, 0x9A, 0x45};
  write(dir + "/payload_range", range);
  return 0;
}
