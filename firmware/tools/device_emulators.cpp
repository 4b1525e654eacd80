// mav-device-emulators: the URG-04LX and the AscTec LL emulators on host
// pseudo-terminals, until SIGINT or SIGTERM, for a flight image that runs
// elsewhere: the booted disk image in qemu (scripts/image --check wires the
// guest's ttyS1 and ttyS2 to these links), or a bench run by hand.
//
//   mav-device-emulators --urg LINK --asctec LINK [--height M]   (--help)
//
// LINK is the stable path each emulator makes (a symbolic link to its pty's
// slave). The scene: a level vehicle standing still at height M (default
// 0.5 m) in a 6 m x 4 m bay at (2, 1.5) facing +x, a pillar of 0.3 m radius
// at (3.5, 2.5); the scanner's mirror steps see the floor.
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "firmware/vehicle_description.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"

namespace {

volatile std::sig_atomic_t stop_requested = 0;
void on_signal(int) { stop_requested = 1; }

double height_m = 0.5;

// Range [mm] along the beam at `angle` from +x in the bay, 0 beyond the URG's 5.6 m.
std::uint16_t bay_range(double angle) {
  const double dx = std::cos(angle), dy = std::sin(angle);
  const double x = 2.0, y = 1.5, w = 6.0, d = 4.0;
  double r = 1e9;
  if (dx > 1e-9) r = std::min(r, (w - x) / dx);
  if (dx < -1e-9) r = std::min(r, -x / dx);
  if (dy > 1e-9) r = std::min(r, (d - y) / dy);
  if (dy < -1e-9) r = std::min(r, -y / dy);
  // the pillar: |p + t (dx, dy) - c| = 0.3, c - p = (1.5, 1.0)
  const double b = 1.5 * dx + 1.0 * dy, c = 1.5 * 1.5 + 1.0 * 1.0 - 0.09, disc = b * b - c;
  if (disc > 0 && b - std::sqrt(disc) > 0) r = std::min(r, b - std::sqrt(disc));
  return r > 5.6 ? 0 : static_cast<std::uint16_t>(r * 1000.0);
}

void bay_scan(std::uint64_t, std::uint16_t* v, std::size_t steps) {
  const double kPi = 3.14159265358979323846;
  const firmware::ScannerDescription& urg = firmware::builtin_vehicle().scanner;
  for (std::size_t i = 0; i < steps; ++i) {
    const int step = static_cast<int>(i);
    if (step < urg.first_step || step > urg.last_step) {
      v[i] = 0;
    } else if (step <= urg.mirror[0].last || step >= urg.mirror[1].first) {
      // via the mirror: 5 cm to it, then down to the floor
      v[i] = static_cast<std::uint16_t>((0.05 + height_m + 0.05) * 1000.0);
    } else {
      v[i] = bay_range((step - 384) * 2.0 * kPi / 1024.0);
    }
  }
}

}  // namespace

static int run_program(int argc, char** argv) {
  std::string urg_link, asctec_link;
  hal::kit::CommandLine cl("mav-device-emulators",
                           "The URG-04LX and the AscTec LL emulators on host pseudo-terminals, until SIGINT or SIGTERM,\n"
                           "for a flight image that runs elsewhere (the booted disk image in qemu, a bench run by hand).\n"
                           "Each LINK is a symbolic link the emulator makes to its pty's slave.");
  cl.output_file("--urg", urg_link, "LINK", "the URG-04LX's link").required()
      .output_file("--asctec", asctec_link, "LINK", "the AscTec LL's link").required()
      .number("--height", height_m, hal::kit::Bounds{0.1, 5.0, true, true}, "M",
              "the vehicle's height above the floor [m]")
      .epilog("Exit status: 0 stopped by a signal, 1 an emulator could not start, 2 bad arguments,\n"
              "70 an internal error.");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  hal::sim::UrgEmulatorConfig uc;
  uc.link_path = urg_link;
  hal::sim::UrgEmulator urg(uc, bay_scan);
  hal::sim::AsctecEmulator asctec(asctec_link, [](hal::TimeNs) {
    hal::sim::AsctecVehicleState s;
    s.height_m = height_m;
    return s;
  });
  if (const int e = urg.start(); e != 0) {
    std::fprintf(stderr, "mav-device-emulators: URG on %s: errno %d\n", urg_link.c_str(), e);
    return 1;
  }
  if (const int e = asctec.start(); e != 0) {
    std::fprintf(stderr, "mav-device-emulators: AscTec on %s: errno %d\n", asctec_link.c_str(), e);
    urg.stop();
    return 1;
  }
  std::printf("mav-device-emulators: URG on %s, AscTec LL on %s, height %.2f m\n", urg_link.c_str(),
              asctec_link.c_str(), height_m);
  std::fflush(stdout);
  while (!stop_requested) {
    timespec ts{0, 100'000'000};
    nanosleep(&ts, nullptr);
  }
  urg.stop();
  asctec.stop();
  std::printf("mav-device-emulators: stopped\n");
  return 0;
}

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("mav-device-emulators", [&] { return run_program(argc, argv); });
}
