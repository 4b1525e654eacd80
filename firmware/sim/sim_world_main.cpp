// mav-sim-world: the simulated world (hal/sim/world: the Pelican in its hold,
// the URG and AscTec emulators behind their wire protocols) in a process of
// its own, on real time, with each serial device on a pseudo-terminal, so the
// actual flight image (inspection-mav) flies it through its real drivers and
// the kernel's ttys. See main()'s declarations (--help) and firmware/README.md ("Real time").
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
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "drivers/mavlink/mavlink_messages.hpp"
#include "firmware/ground_link/key_file.hpp"
#include "firmware/sim/hil_flight.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/kit/number_text.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/udp/udp_port.hpp"
#include "hal/sim/serial/pty_bridge.hpp"
#include "hal/sim/world/sim_world.hpp"
#include "hal/virtual_clock.hpp"

namespace {

namespace world = hal::sim::world;

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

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
    const auto v = hal::kit::parse_double(rest.substr(eq + 1));
    if (!v || *v < 0) {
      why = "bad value '" + rest.substr(eq + 1) + "'";
      return false;
    }
    f.value = *v;
    rest.resize(eq);
  }
  if (const auto plus = rest.find('+'); plus != std::string::npos) {
    const auto d = hal::kit::parse_double(rest.substr(plus + 1));
    if (!d || *d <= 0) {
      why = "bad duration '" + rest.substr(plus + 1) + "'";
      return false;
    }
    f.duration_s = *d;
    rest.resize(plus);
  }
  const auto t = hal::kit::parse_double(rest);
  if (!t || *t < 0) {
    why = "bad time '" + rest + "'";
    return false;
  }
  f.at_s = *t;
  return true;
}

// The optical tracker's base station on the MAVLink link: each fix as
// VISION_POSITION_ESTIMATE, sent when the world's tracker model delivers it
// (its latency, losses and occlusions), stamped with its measurement time
// on CLOCK_MONOTONIC (the image's clock on this machine: the image's ground
// link takes a sender's stamps as its own clock until a TIMESYNC with that
// sender says otherwise, and the image exchanges TIMESYNC only with the
// ground station). Signed with the vehicle key when given one (--tracker-key:
// an image with a key takes only signed fixes, as they move its estimate),
// on its own link id, timestamps from CLOCK_REALTIME; else unsigned. Not
// flight code: sent from the world's loop, which allocates anyway.
class TrackerStation {
 public:
  static constexpr std::uint8_t kSystemId = 200;     // the base station's tracker, beside the GCS's 255
  static constexpr std::uint8_t kComponentId = 197;  // MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY
  static constexpr std::uint8_t kLinkId = 2;         // the ground station's own links are others
  void sign_with(const drivers::mavlink::SigningKey& key) {
    signer_.key = key;
    signer_.link_id = kLinkId;
    signing_ = true;
  }
  bool open(const hal::DatagramAddress& to, std::string& why) {
    hal::posix::UdpConfig c;
    c.peer = to;
    if (const hal::DatagramResult r = port_.open(c); !r.ok()) {
      why = std::string(hal::to_string(r.error)) + " (" + std::strerror(r.sys_errno) + ")";
      return false;
    }
    return true;
  }
  // f.t on the world's clock, whose 0 is `t0` on CLOCK_MONOTONIC.
  void send(const hal::sim::TrackerFix& f, hal::TimeNs t0) {
    namespace ml = drivers::mavlink;
    ml::VisionPositionEstimate v;
    v.usec = static_cast<std::uint64_t>((t0 + f.t) / 1000);
    v.x = static_cast<float>(f.position.x());  // W (x north, y west, z up) -> NED
    v.y = static_cast<float>(-f.position.y());
    v.z = static_cast<float>(-f.position.z());
    v.roll = v.pitch = v.yaw = std::numeric_limits<float>::quiet_NaN();  // one LED: no attitude
    const float var = static_cast<float>(f.sigma * f.sigma);
    v.covariance[0] = v.covariance[6] = v.covariance[11] = var;  // the upper triangle's x, y, z variances
    ml::FrameHeader h;
    h.seq = seq_++;
    h.system_id = kSystemId;
    h.component_id = kComponentId;
    if (signing_) {
      timespec wall{};
      clock_gettime(CLOCK_REALTIME, &wall);
      signer_.advance_to(ml::signing_timestamp_from_unix_ns(static_cast<std::int64_t>(wall.tv_sec) * hal::kNsPerS +
                                                            wall.tv_nsec));
    }
    const std::size_t n = ml::encode(v, h, frame_.data(), frame_.size(), signing_ ? &signer_ : nullptr);
    if (port_.send(frame_.data(), n).ok()) {
      ++sent_;
    } else {
      ++failed_;  // the image not listening yet (it starts after the world), or gone
    }
  }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t failed() const { return failed_; }

 private:
  hal::posix::UdpPort port_;
  std::array<std::uint8_t, drivers::mavlink::kMaxFrameBytes> frame_{};
  drivers::mavlink::Signer signer_;
  bool signing_ = false;
  std::uint8_t seq_ = 0;
  std::uint64_t sent_ = 0, failed_ = 0;
};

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

static int run_program(int argc, char** argv) {
  firmware::sim::HilConfig cfg;
  std::string link_dir, truth_path, tracker_to, tracker_key;
  double run_for = 0;
  std::array<double, 3> start{cfg.start_x, cfg.start_y, 0.0};  // x, y [m], yaw [deg]
  hal::kit::CommandLine cl(
      "mav-sim-world",
      "The simulated hold and vehicle on real time, its serial devices on pseudo-terminals:\n"
      "  DIR/asctec  the AscTec LL autopilot (attitude, IMU, pressure height, battery, CTRL_INPUT)\n"
      "  DIR/urg     the Hokuyo URG-04LX (SCIP 2.0, scans ray-cast in the hold)\n"
      "Fly it with: inspection-mav --no-realtime --asctec DIR/asctec --urg DIR/urg --mission M --start\n"
      "             --start-pose X,Y,YAW_DEG (the same start as here).\n"
      "Not across the process boundary: the ground camera (its V4L2 emulator is an in-process\n"
      "syscall seam; the image flies on laser, heights and IMU), the DroneCAN devices (a virtual\n"
      "bus in-process). The optical tracker's fixes cross with --tracker-to: to the image's\n"
      "ground link (inspection-mav --gcs ... --gcs-local-port PORT) as VISION_POSITION_ESTIMATE.");
  cl.output_dir("--link-dir", link_dir, "DIR", "where the device links go (created if missing; its parent must exist)")
      .required()
      .count("--seed", cfg.seed, 0, hal::kit::CommandLine::kNoLimit, "N", "the world's seed")
      .flag("--wind", cfg.wind, "mean wind, turbulence and gusts on")
      .repeated("--fault", "KIND@T[+D][=V]",
                "KIND at T seconds after the start, for D seconds (default: the rest of\n"
                "the run), value V (the kind's default if omitted); KIND: laser-unplugged,\n"
                "autopilot-corrupt (=fraction of frames, 0.1), battery-low (=charge, 0.1),\n"
                "serial-switch-off, tracker-lost (with --tracker-to; camera faults have no\n"
                "effect here)",
                [&cfg](std::string_view v) -> std::string {
                  world::WorldFault f;
                  std::string why;
                  if (!parse_fault(std::string(v), f, why)) return why;
                  cfg.faults.push_back(f);
                  return {};
                })
      .numbers("--start", start, hal::kit::Bounds::any(), "X,Y,YAW_DEG", "the vehicle's start on the floor")
      .output_file("--truth", truth_path, "FILE",
                   "10 Hz CSV written at the end: t,x,y,z,yaw,on_ground,motors_on,wall_contacts\n"
                   "(t [s] since the start, metres, yaw [rad], wall_contacts: walls and ceiling)")
      .text("--tracker-to", tracker_to, "udp:A.B.C.D[:PORT]",
            "send the optical tracker's fixes (latency, losses, occlusions) to the image's\n"
            "ground link as VISION_POSITION_ESTIMATE from system 200 (default: not sent)")
      .text("--tracker-key", tracker_key, "FILE",
            "sign those fixes with the vehicle key in FILE (scripts/provision-key's; mode 0600):\n"
            "an image with a key takes only signed fixes (default: unsigned)")
      .number("--for", run_for, hal::kit::Bounds::above(0), "S", "stop after S seconds (default: on SIGINT or SIGTERM only)")
      .hide_default()
      .epilog("Prints \"mav-sim-world: ready DIR\" on stdout once the links exist. Exit status 0, 1 when\n"
              "the world could not start, 2 on bad arguments, 70 an internal error.");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  cfg.start_x = start[0];
  cfg.start_y = start[1];
  const double start_yaw_deg = start[2];
  cfg.start_yaw = start_yaw_deg * 3.14159265358979323846 / 180.0;
  cfg.camera = false;

  hal::DatagramAddress tracker_address{};
  if (!tracker_to.empty() &&
      (tracker_to.rfind("udp:", 0) != 0 || !hal::posix::parse_udp_address(tracker_to.c_str() + 4, tracker_address))) {
    return cl.fail("--tracker-to", "needs udp:A.B.C.D[:PORT] (numeric IPv4)", tracker_to);
  }
  drivers::mavlink::SigningKey key{};
  if (!tracker_key.empty()) {
    if (tracker_to.empty()) return cl.fail("--tracker-key", "needs --tracker-to", tracker_key);
    if (std::string why; !firmware::read_signing_key_file(tracker_key, key, why)) {
      return cl.fail("--tracker-key", why.c_str(), tracker_key);
    }
  }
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
      std::snprintf(why, sizeof why, "is not inside the hold [%.1f, %.1f] x [%.1f, %.1f] with 0.5 m to spare", lo.x(),
                    hi.x(), lo.y(), hi.y());
      char got[64];
      std::snprintf(got, sizeof got, "%g,%g,%g", start[0], start[1], start[2]);
      return cl.fail("--start", why, got);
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

  std::optional<TrackerStation> tracker;
  if (!tracker_to.empty()) {
    tracker.emplace();
    if (!tracker_key.empty()) tracker->sign_with(key);
    if (std::string why; !tracker->open(tracker_address, why)) {
      std::fprintf(stderr, "mav-sim-world: --tracker-to %s: %s\n", tracker_to.c_str(), why.c_str());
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
  // The wall clock at truth.csv's t = 0, so that another process (a ground
  // station timing its commands) can place its own times on the truth.
  timespec wall{};
  clock_gettime(CLOCK_REALTIME, &wall);
  std::fprintf(stderr, "mav-sim-world: time 0 is unix %lld.%06ld s\n", static_cast<long long>(wall.tv_sec),
               static_cast<long>(wall.tv_nsec / 1000));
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
    if (tracker) {
      for (hal::sim::TrackerFix f; sim.pop_tracker_fix(f);) tracker->send(f, t0);
    }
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
  if (tracker) {
    std::fprintf(stderr, "mav-sim-world: tracker fixes to %s: %llu sent, %llu send failures, %llu lost, %llu occluded\n",
                 tracker_to.c_str(), static_cast<unsigned long long>(tracker->sent()),
                 static_cast<unsigned long long>(tracker->failed()),
                 static_cast<unsigned long long>(sim.tracker().counts().lost_packets),
                 static_cast<unsigned long long>(sim.tracker().counts().occlusions));
  }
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

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("mav-sim-world", [&] { return run_program(argc, argv); });
}
