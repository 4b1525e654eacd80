// mav-sim-world: the simulated world (hal/sim/world: the Pelican in its hold,
// the URG and AscTec emulators behind their wire protocols) in a process of
// its own, on real time, with each serial device on a pseudo-terminal, so the
// actual flight image (inspection-mav) flies it through its real drivers and
// the kernel's ttys. See usage() and firmware/README.md ("Real time").
//
// Each millisecond of real time: the world's virtual clock is set to the
// steady clock's time since the start and the world steps (the vehicle
// advances, the emulators read what is due and answer); then each bridge
// relays both ways between its pty and the device's SerialLink, whose pacing
// gives the line's timing (57600 baud for the AscTec LL) on the world's side.
// The pty itself takes any baud rate the driver sets.
#include <signal.h>
#include <sys/stat.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/sim/hil_flight.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/sim/serial/pty_bridge.hpp"
#include "hal/sim/world/sim_world.hpp"
#include "hal/virtual_clock.hpp"

namespace {

namespace world = hal::sim::world;

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: mav-sim-world --link-dir DIR [--seed N] [--wind] [--fault KIND@T[+D][=V]]...\n"
               "                     [--start X,Y,YAW_DEG] [--truth FILE] [--for S]\n"
               "The simulated hold and vehicle on real time, its serial devices on pseudo-terminals:\n"
               "  DIR/asctec  the AscTec LL autopilot (attitude, IMU, pressure height, battery, CTRL_INPUT)\n"
               "  DIR/urg     the Hokuyo URG-04LX (SCIP 2.0, scans ray-cast in the hold)\n"
               "Fly it with: inspection-mav --no-realtime --asctec DIR/asctec --urg DIR/urg --mission M --start\n"
               "             --start-pose X,Y,YAW_DEG (the same start as here).\n"
               "Not across the process boundary: the ground camera (its V4L2 emulator is an in-process\n"
               "syscall seam; the image flies on laser, heights and IMU), the DroneCAN devices (a virtual\n"
               "bus in-process) and the optical tracker's fixes (no ground link exists yet).\n"
               "  --link-dir DIR  where the device links go (created if missing)\n"
               "  --seed N        the world's seed (default 1)\n"
               "  --wind          mean wind, turbulence and gusts on\n"
               "  --fault         KIND at T seconds after the start, for D seconds (default: the rest of\n"
               "                  the run), value V (the kind's default if omitted); KIND: laser-unplugged,\n"
               "                  autopilot-corrupt (=fraction of frames, 0.1), battery-low (=charge, 0.1),\n"
               "                  serial-switch-off (camera and tracker faults have no effect here)\n"
               "  --start X,Y,YAW_DEG  the vehicle's start on the floor (default 2,2,0)\n"
               "  --truth FILE    10 Hz CSV written at the end: t,x,y,z,yaw,on_ground,motors_on,wall_contacts\n"
               "                  (t [s] since the start, metres, yaw [rad], wall_contacts: walls and ceiling)\n"
               "  --for S         stop after S seconds (default: on SIGINT or SIGTERM only)\n"
               "Prints \"mav-sim-world: ready DIR\" on stdout once the links exist. Exit status 0, 1 when\n"
               "the world could not start, 2 on bad arguments.\n");
}

[[noreturn]] void bad(const std::string& what) {
  std::fprintf(stderr, "mav-sim-world: %s (--help for usage)\n", what.c_str());
  std::exit(2);
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return errno == 0 && *end == '\0' && std::isfinite(out);
}

// "laser-unplugged@10+5", "battery-low@20=0.05", "autopilot-corrupt@8+5=0.1".
bool parse_fault(const std::string& spec, world::WorldFault& f, std::string& why) {
  const auto at = spec.find('@');
  if (at == std::string::npos) {
    why = "no '@T'";
    return false;
  }
  const std::string kind = spec.substr(0, at);
  bool known = false;
  for (int k = 0; k <= static_cast<int>(world::FaultKind::serial_switch_off); ++k) {
    if (kind == world::to_string(static_cast<world::FaultKind>(k))) {
      f.kind = static_cast<world::FaultKind>(k);
      known = true;
    }
  }
  if (!known) {
    why = "unknown kind '" + kind + "'";
    return false;
  }
  std::string rest = spec.substr(at + 1);
  if (const auto eq = rest.find('='); eq != std::string::npos) {
    if (!parse_double(rest.substr(eq + 1), f.value) || f.value < 0) {
      why = "bad value '" + rest.substr(eq + 1) + "'";
      return false;
    }
    rest.resize(eq);
  }
  if (const auto plus = rest.find('+'); plus != std::string::npos) {
    if (!parse_double(rest.substr(plus + 1), f.duration_s) || f.duration_s <= 0) {
      why = "bad duration '" + rest.substr(plus + 1) + "'";
      return false;
    }
    rest.resize(plus);
  }
  if (!parse_double(rest, f.at_s) || f.at_s < 0) {
    why = "bad time '" + rest + "'";
    return false;
  }
  return true;
}

bool parse_start(const std::string& s, double& x, double& y, double& yaw_deg) {
  const auto a = s.find(','), b = a == std::string::npos ? a : s.find(',', a + 1);
  if (a == std::string::npos || b == std::string::npos) return false;
  return parse_double(s.substr(0, a), x) && parse_double(s.substr(a + 1, b - a - 1), y) &&
         parse_double(s.substr(b + 1), yaw_deg);
}

struct TruthRow {
  double t, x, y, z, yaw;
  bool on_ground, motors_on;
  int wall_contacts;
};

bool write_truth(const std::string& path, const std::vector<TruthRow>& rows) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "t,x,y,z,yaw,on_ground,motors_on,wall_contacts\n");
  for (const TruthRow& r : rows) {
    std::fprintf(f, "%.3f,%.4f,%.4f,%.4f,%.5f,%d,%d,%d\n", r.t, r.x, r.y, r.z, r.yaw, r.on_ground ? 1 : 0,
                 r.motors_on ? 1 : 0, r.wall_contacts);
  }
  return std::fclose(f) == 0;
}

void print_bridge(const char* name, const hal::sim::PtyBridge& b) {
  const hal::sim::PtyBridgeCounters& c = b.counters();
  std::fprintf(stderr,
               "mav-sim-world: %s bytes to device %llu to pty %llu, dropped (no reader) %llu (hang-up) %llu, held max "
               "%llu, opens %llu, hang-ups %llu, replugs %llu, errors %llu\n",
               name, static_cast<unsigned long long>(c.to_device), static_cast<unsigned long long>(c.to_pty),
               static_cast<unsigned long long>(c.dropped_no_reader), static_cast<unsigned long long>(c.dropped_hang_up),
               static_cast<unsigned long long>(c.held_max), static_cast<unsigned long long>(c.peer_opens),
               static_cast<unsigned long long>(c.hang_ups), static_cast<unsigned long long>(c.replugs),
               static_cast<unsigned long long>(c.errors));
}

}  // namespace

int main(int argc, char** argv) {
  firmware::sim::HilConfig cfg;
  std::string link_dir, truth_path;
  double run_for = 0;
  double start_yaw_deg = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) bad(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else if (a == "--link-dir") {
      link_dir = value();
    } else if (a == "--seed") {
      const std::string v = value();
      char* end = nullptr;
      errno = 0;
      const unsigned long long s = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || errno != 0 || v[0] == '-') bad("--seed: not a non-negative integer: '" + v + "'");
      cfg.seed = s;
    } else if (a == "--wind") {
      cfg.wind = true;
    } else if (a == "--fault") {
      const std::string v = value();
      world::WorldFault f;
      std::string why;
      if (!parse_fault(v, f, why)) bad("--fault '" + v + "': " + why);
      cfg.faults.push_back(f);
    } else if (a == "--start") {
      const std::string v = value();
      if (!parse_start(v, cfg.start_x, cfg.start_y, start_yaw_deg)) bad("--start: not X,Y,YAW_DEG: '" + v + "'");
    } else if (a == "--truth") {
      truth_path = value();
    } else if (a == "--for") {
      const std::string v = value();
      if (!parse_double(v, run_for) || run_for <= 0) bad("--for: not a positive number of seconds: '" + v + "'");
    } else {
      bad("unknown option '" + a + "'");
    }
  }
  if (link_dir.empty()) bad("--link-dir DIR is required");
  cfg.start_yaw = start_yaw_deg * 3.14159265358979323846 / 180.0;
  cfg.camera = false;

  if (::mkdir(link_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "mav-sim-world: cannot create %s: %s\n", link_dir.c_str(), std::strerror(errno));
    return 1;
  }
  const world::SimWorldConfig wc = firmware::sim::world_config_for(cfg);
  {
    // Inside the hold, clear of the walls (the vehicle's half-width and more).
    const Eigen::Vector3d& lo = wc.vehicle.hold.min;
    const Eigen::Vector3d& hi = wc.vehicle.hold.max;
    if (cfg.start_x < lo.x() + 0.5 || cfg.start_x > hi.x() - 0.5 || cfg.start_y < lo.y() + 0.5 ||
        cfg.start_y > hi.y() - 0.5) {
      char why[160];
      std::snprintf(why, sizeof why, "--start %.2f,%.2f is not inside the hold [%.1f, %.1f] x [%.1f, %.1f] with 0.5 m to spare",
                    cfg.start_x, cfg.start_y, lo.x(), hi.x(), lo.y(), hi.y());
      bad(why);
    }
  }

  hal::VirtualClock clock(0);
  world::SimWorld sim(wc, clock);
  hal::sim::PtyBridge asctec(sim.asctec_port(), sim.asctec_path(), sim.asctec_baud(), link_dir + "/asctec");
  hal::sim::PtyBridge urg(sim.urg_port(), sim.urg_path(), wc.scanner.baud, link_dir + "/urg");
  for (auto [name, bridge] : {std::pair<const char*, hal::sim::PtyBridge*>{"asctec", &asctec}, {"urg", &urg}}) {
    if (const int e = bridge->open(); e != 0) {
      std::fprintf(stderr, "mav-sim-world: cannot make the %s pseudo-terminal in %s: %s\n", name, link_dir.c_str(),
                   std::strerror(e));
      return 1;
    }
  }

  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::vector<TruthRow> truth;
  truth.reserve(run_for > 0 ? static_cast<std::size_t>(run_for * 10) + 16 : 36000);
  std::printf("mav-sim-world: ready %s\n", link_dir.c_str());
  std::fflush(stdout);

  constexpr hal::TimeNs kStep = hal::kNsPerMs;
  constexpr hal::TimeNs kTruthPeriod = 100 * hal::kNsPerMs;
  hal::posix::MonotonicClock real;
  const hal::TimeNs t0 = real.now();
  const hal::TimeNs t_end = run_for > 0 ? hal::from_seconds(run_for) : -1;
  hal::TimeNs next = t0, next_truth = 0;
  std::uint64_t steps = 0, late = 0, resyncs = 0;
  hal::TimeNs max_late = 0, max_step = 0;
  hal::TimeNs elapsed = 0;
  while (g_stop == 0) {
    next += kStep;
    real.sleep_until(next);
    const hal::TimeNs wake = real.now();
    const hal::TimeNs lateness = wake - next;
    if (lateness > kStep) ++late;
    max_late = std::max(max_late, lateness);
    if (lateness > 50 * kStep) {  // far behind (the machine stalled): no burst of catching up
      next = wake;
      ++resyncs;
    }
    elapsed = wake - t0;
    sim.step(elapsed);
    asctec.step();
    urg.step();
    ++steps;
    if (elapsed >= next_truth) {
      const hal::sim::TruthState& s = sim.vehicle().truth();
      truth.push_back({hal::to_seconds(elapsed), s.position.x(), s.position.y(), s.position.z(), s.yaw, s.on_ground,
                       s.motors_on, sim.vehicle().wall_collision_count()});
      next_truth += kTruthPeriod;
    }
    max_step = std::max(max_step, real.now() - wake);
    if (t_end > 0 && elapsed >= t_end) break;
  }
  asctec.close();
  urg.close();

  std::fprintf(stderr,
               "mav-sim-world: stopped after %.3f s: steps %llu, late (> 1 ms) %llu, max lateness %.3f ms, resyncs %llu, "
               "max step %.3f ms, scans %llu, commands %llu\n",
               hal::to_seconds(elapsed), static_cast<unsigned long long>(steps), static_cast<unsigned long long>(late),
               static_cast<double>(max_late) / 1e6, static_cast<unsigned long long>(resyncs),
               static_cast<double>(max_step) / 1e6, static_cast<unsigned long long>(sim.counters().scans),
               static_cast<unsigned long long>(sim.counters().commands));
  print_bridge("asctec", asctec);
  print_bridge("urg", urg);
  if (!truth_path.empty()) {
    if (!write_truth(truth_path, truth)) {
      std::fprintf(stderr, "mav-sim-world: cannot write %s: %s\n", truth_path.c_str(), std::strerror(errno));
      return 1;
    }
    std::fprintf(stderr, "mav-sim-world: truth (%zu rows) in %s\n", truth.size(), truth_path.c_str());
  }
  return 0;
}
