// The flight image against emulated devices: the URG and the AscTec LL
// emulators answer on pseudo-terminals, inspection-mav is started on them as
// it would be on the vehicle, and what it reports at the end must show the
// drivers' samples going through the estimation loop into a valid estimate.
#include <catch2/catch.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/vehicle_description.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"

extern char** environ;

namespace {

// A level scanner 5 cm above a body at 0.5 m, in a 6 m x 4 m bay with a
// pillar, the body at (2, 1.5) facing +x; the mirror steps see the floor.
void bay(std::uint64_t, std::uint16_t* v, std::size_t steps) {
  const double kPi = 3.14159265358979323846;
  for (std::size_t i = 0; i < steps; ++i) {
    const int step = static_cast<int>(i);
    // The steps and mirror sectors the image requests (its built-in vehicle description).
    const firmware::ScannerDescription& urg = firmware::builtin_vehicle().scanner;
    if (step < urg.first_step || step > urg.last_step) {
      v[i] = 0;
      continue;
    }
    if (step <= urg.mirror[0].last || step >= urg.mirror[1].first) {  // the mirrors: 5 cm to the mirror, 0.55 m down
      v[i] = 600;
      continue;
    }
    const double a = (step - 384) * 2.0 * kPi / 1024.0;
    const double dx = std::cos(a), dy = std::sin(a);
    double r = 1e9;
    if (dx > 1e-9) r = std::min(r, (6.0 - 2.0) / dx);
    if (dx < -1e-9) r = std::min(r, -2.0 / dx);
    if (dy > 1e-9) r = std::min(r, (4.0 - 1.5) / dy);
    if (dy < -1e-9) r = std::min(r, -1.5 / dy);
    // A pillar of 0.3 m radius at (3.5, 2.5).
    const double px = 1.5, py = 1.0, b = px * dx + py * dy, c = px * px + py * py - 0.09, disc = b * b - c;
    if (disc > 0 && b - std::sqrt(disc) > 0) r = std::min(r, b - std::sqrt(disc));
    v[i] = r > 5.6 ? 0 : static_cast<std::uint16_t>(r * 1000.0);
  }
}

std::string run(const std::string& bin, const std::string& asctec, const std::string& urg, const std::string& out) {
  const std::string cmd = bin + " --no-realtime --run-for 4 --status-period 1 --asctec " + asctec + " --urg " + urg +
                          " 2>" + out;
  const int rc = std::system(cmd.c_str());
  (void)rc;
  std::ifstream f(out);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("the flight image fuses the emulated scanner's and autopilot's samples into a valid estimate",
          "[firmware][integration]") {
  char dir_template[] = "/tmp/mav-devices-XXXXXX";
  const char* dir = mkdtemp(dir_template);
  REQUIRE(dir != nullptr);
  const std::string urg_path = std::string(dir) + "/urg", asctec_path = std::string(dir) + "/asctec";

  hal::sim::UrgEmulatorConfig uc;
  uc.link_path = urg_path;
  hal::sim::UrgEmulator urg(uc, bay);
  hal::sim::AsctecEmulator asctec(asctec_path, [](hal::TimeNs) {
    hal::sim::AsctecVehicleState s;
    s.height_m = 0.5;
    return s;
  });
  REQUIRE(urg.start() == 0);
  REQUIRE(asctec.start() == 0);

  // --check first: both devices answer, exit 0.
  const std::string check_cmd = std::string(MAV_FLIGHT_IMAGE) + " --no-realtime --check --asctec " + asctec_path +
                                " --urg " + urg_path + " 2>" + dir + "/check.txt";
  const int check_rc = std::system(check_cmd.c_str());
  {
    std::ifstream f(std::string(dir) + "/check.txt");
    std::stringstream c;
    c << f.rdbuf();
    INFO(c.str());
    CHECK(check_rc == 0);
    CHECK(c.str().find("check: 2 of 2 devices answered") != std::string::npos);
    CHECK(c.str().find("device urg (" + urg_path + ") up") != std::string::npos);
  }
  const std::string log = run(MAV_FLIGHT_IMAGE, asctec_path, urg_path, std::string(dir) + "/stderr.txt");
  urg.stop();
  asctec.stop();
  INFO(log);
  // The drivers delivered, the loop drained, the fusion used them.
  unsigned long long scans = 0, frames = 0, samples = 0, valid = 0;
  const auto at = log.find("inspection-mav: drivers:");
  REQUIRE(at != std::string::npos);
  REQUIRE(std::sscanf(log.c_str() + at,
                      "inspection-mav: drivers: urg %*s %llu scans; asctec %llu frames; estimation %llu samples, "
                      "log blocks %*u (dropped %*u); control read %llu valid estimates",
                      &scans, &frames, &samples, &valid) == 4);
  CHECK(scans >= 10);      // 4 s at 10 Hz, after the handshake
  CHECK(frames >= 50);     // IMU_CALCDATA polled at 50 Hz
  CHECK(samples > scans);  // attitude, IMU and heights besides the scans
  CHECK(valid > 100);      // the control loop (200 Hz) saw a valid position for over half a second
  // A status line (every second) shows the fusion valid with its sources in use.
  CHECK(log.find("fusion position valid height valid") != std::string::npos);
  CHECK(log.find("laser in") != std::string::npos);
  CHECK(log.find("mirror_height in") != std::string::npos);
  // Every driver printed the same way from its common snapshot, after it stopped.
  unsigned connects = 0;
  unsigned long long published = 0;
  const auto urg_line = log.rfind("inspection-mav: driver urg ");
  REQUIRE(urg_line != std::string::npos);
  REQUIRE(std::sscanf(log.c_str() + urg_line, "inspection-mav: driver urg stopped down connects %u published %llu",
                      &connects, &published) == 2);
  CHECK(connects >= 1);
  CHECK(published == scans);
  const auto asctec_line = log.rfind("inspection-mav: driver asctec ");
  REQUIRE(asctec_line != std::string::npos);
  REQUIRE(std::sscanf(log.c_str() + asctec_line,
                      "inspection-mav: driver asctec stopped down connects %u published %llu", &connects,
                      &published) == 2);
  CHECK(connects >= 1);
  CHECK(published == frames);
}
