// The flight image's main: builds the topology (firmware/topology.hpp) on the
// vehicle's devices (hal/posix: termios serial ports, V4L2, SocketCAN, the
// monotonic clock), starts it, flies the mission it is given when told to,
// and runs until a signal ends it. It never exits while it flies: a stop
// signal in flight lands the vehicle first.
//
// Signals (the operator's controls until the ground link exists):
//   SIGINT, SIGTERM  stop: on the floor at once; in flight land where it is,
//                    then exit once disarmed with the motors off
//   SIGUSR2          start the loaded mission (the same as --start)
//   SIGUSR1          resume the mission after the safety pilot handed back
//                    (the serial switch on again)
// If this process dies in flight the ARM7 stops receiving CTRL_INPUT and its
// own emergency behaviour flies on (firmware/README.md, "The flight image").
//
// Exit status: 0 stopped cleanly (after a landing when one was flown);
// 1 a device or file it needs could not be set up; 2 bad arguments, a bad
// vehicle description or a mission refused by validation; 3 the start was
// refused until --start-timeout ran out (the reason is printed); 4 the run
// ended with a required device that never answered (each named); 70 an
// exception ended the work (one line "inspection-mav: internal error: ...").
#include <pthread.h>
#include <signal.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <ctime>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "control/mission/mission.hpp"
#include "firmware/build_info.hpp"
#include "firmware/device_watch.hpp"
#include "firmware/topology.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/kit/thread_guard.hpp"
#include "hal/posix/can/socket_can_bus.hpp"
#include "firmware/ground_link_inputs.hpp"
#include "firmware/ground_link/catalog_revisits.hpp"
#include "firmware/ground_link/flight_commands.hpp"
#include "firmware/ground_link/ground_link.hpp"
#include "firmware/ground_link/radio_watch.hpp"
#include "firmware/ground_link/key_file.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/udp/udp_port.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/serial_stream_port.hpp"
#include "hal/posix/video/video_syscalls.hpp"
#include "hal/replay/euroc.hpp"

namespace {

// The run ended (a signal, --run-for, a landing) while a required device had
// never answered (firmware/README.md, "The flight image").
constexpr int kExitDeviceNeverAnswered = 4;

// Every device path, rate and calibration not given here comes from the vehicle description.
struct Options {
  bool realtime = true;
  std::string vehicle;             // the vehicle description ("": the built-in one)
  bool print_config = false;
  std::string asctec;              // the AscTec LL processor's serial port ("": the description's)
  std::string urg;                 // the Hokuyo URG-04LX ("": the description's)
  std::string log;                 // the estimator log ("": none)
  std::string catalog;             // the image catalog the captures go into ("": none)
  std::string camera;              // the downward uEye (V4L2) ("": the description's)
  std::string camera_calibration;  // "": no camera odometer; "vehicle": the description's; else a cam0/sensor.yaml
  std::string can;                 // the CAN interface of the DroneCAN devices ("": none)
  std::string mission;             // a mission file to load ("": none)
  bool start = false;              // start the mission as soon as the preflight passes
  double start_timeout_s = 30;     // give up on a start the preflight keeps refusing
  bool exit_when_landed = false;
  bool have_start_pose = false;
  double start_x = 0, start_y = 0, start_yaw_deg = 0;
  bool devices = true;
  std::string require;          // the devices a start needs ("": asctec,urg and the camera and CAN when used)
  bool check = false;           // open every device, report, exit
  double check_timeout_s = 5;
  double run_for_s = 0;         // 0: until a signal
  double status_period_s = 10;  // 0: no periodic status
  std::string gcs;              // the ground station, "udp:HOST[:PORT]" or "serial:TTY[:BAUD]" ("": no ground link)
  std::string gcs_key;          // the vehicle's MAVLink signing key file ("": commands all denied)
  std::uint32_t gcs_system_id = 1;  // this vehicle's MAVLink system id on the base station's network
  std::uint32_t gcs_local_port = 0;  // the UDP port the link listens on (0: any free one)
};

std::string version_line() {
  char b[256];
  std::snprintf(b, sizeof b, "inspection-mav %s (%s), target %s, %s build", firmware::kVersion, firmware::kGitRevision,
                firmware::kBuildTarget, firmware::kBuildType);
  return b;
}

void print_version() { std::printf("%s\n", version_line().c_str()); }

// What --help prints after the options: signals, exit status, the components.
std::string help_epilog() {
  std::string t =
      "signals: SIGINT/SIGTERM stop (in flight: land, then exit once disarmed), SIGUSR2 start the\n"
      "         mission, SIGUSR1 resume it after the safety pilot handed back\n"
      "exit status: 0 clean stop (--check: every device answered), 1 a device or file could not be set\n"
      "             up (--check: one did not answer), 2 bad arguments or a refused mission, 3 the start\n"
      "             stayed refused for --start-timeout, 4 the run ended with a required device (--require)\n"
      "             that never answered (each named), 70 an internal error (an exception, in any thread:\n"
      "             one line naming it)\n\n"
      "components wired in this image (firmware/topology.hpp):\n"
      "  hal        posix: CLOCK_MONOTONIC, absolute-deadline sleeps, termios serial ports, V4L2, SocketCAN\n"
      "  driver     asctec: LL processor link (attitude, IMU, pressure height, status, CTRL_INPUT)\n"
      "  driver     urg: Hokuyo URG-04LX, SCIP 2.0, the steps and mirror sectors of the vehicle description\n"
      "  driver     ueye: downward camera over V4L2 (with --camera-calibration)\n"
      "  driver     dronecan: battery monitor and rangefinder (with --can)\n"
      "  worker     laser: laser odometry and mirror heights on each scan\n"
      "  worker     camera: ground-camera odometer on each frame (with --camera-calibration)\n"
      "  worker     capture: pose-tagged images into the catalog (with --catalog)\n"
      "  estimation fusion: laser odometer, mirror heights, baro, camera increments, tracker, EKF\n"
      "             with per-source health";
  for (const firmware::LoopSpec& l : {firmware::kEstimationLoop, firmware::kControlLoop}) {
    char b[256];
    std::snprintf(b, sizeof b, "\n  loop       %-10s %6.1f Hz  SCHED_FIFO %d  steps: %s", l.name, l.rate_hz,
                  l.fifo_priority, l.steps);
    t += b;
  }
  return t;
}

// Returns nothing to go on, or the status to exit with (0 after --help, --version).
std::optional<int> parse_args(int argc, char** argv, Options& opt) {
  bool show_version = false;
  std::array<double, 3> pose{0, 0, 0};
  hal::kit::Bounds seconds = hal::kit::Bounds::at_least(0);
  hal::kit::CommandLine cl("inspection-mav", version_line() + "\nOnboard flight software of the vessel-inspection MAV.");
  cl.flag("--version", show_version, "print the version line and exit")
      .text("--vehicle", opt.vehicle, "FILE",
            "the vehicle description (mountings, scanner steps and mirrors,\n"
            "camera, autopilot scaling, battery); default: the one built in\n"
            "from firmware/vehicles/pelican.yaml")
      .flag("--print-config", opt.print_config, "print the vehicle description as resolved (YAML) and exit")
      .off_switch("--no-realtime", opt.realtime, "do not ask for SCHED_FIFO, mlockall or a pinned CPU")
      .text("--asctec", opt.asctec, "TTY", "the autopilot's serial port (default: the description's)")
      .text("--urg", opt.urg, "TTY", "the laser scanner (default: the description's)")
      .text("--camera", opt.camera, "DEV", "the downward camera (default: the description's)")
      .text("--camera-calibration", opt.camera_calibration, "vehicle|SENSOR.yaml",
            "run the camera odometer with the description's calibration\n"
            "('vehicle') or a EuRoC cam0/sensor.yaml; without it it is off")
      .text("--can", opt.can, "IFACE", "the DroneCAN bus (battery monitor, rangefinder); default: none")
      .output_file("--log", opt.log, "FILE", "write the estimator log (every input of the fusion) to FILE")
      // a store kept and added to: checked here like every output (an existing
      // writable folder, or one new level in one); its open names what else is wrong (exit 1)
      .output_dir("--catalog", opt.catalog, "DIR",
            "store each capture request's next camera frame with the pose at its\n"
            "exposure time into the image catalog DIR (needs --camera-calibration;\n"
            "payload/README.md); its rows carry the mission file's name")
      .text("--mission", opt.mission, "FILE",
            "load a mission (.json or QGroundControl .plan); a mission that\n"
            "fails validation is refused here, naming the item and field")
      .flag("--start", opt.start, "arm and fly it as soon as the preflight passes (else SIGUSR2 starts it)")
      .number("--start-timeout", opt.start_timeout_s, seconds, "S",
              "give up a start the preflight refuses for S seconds (exit 3)")
      .numbers("--start-pose", pose, hal::kit::Bounds::any(), "X,Y,YAW_DEG",
               "where the vehicle stands in the hold frame [m, m, deg]: the estimate's\n"
               "origin (default: the fusion initialises itself at the origin)")
      .hide_default()
      .flag("--exit-when-landed", opt.exit_when_landed, "exit once a flown mission has ended disarmed with the motors off")
      .value("--require", "LIST",
             "the devices without which a start is refused, of asctec,urg,camera,dronecan\n"
             "(default: asctec,urg, and camera/dronecan when they are configured)",
             [&opt](std::string_view v) -> std::string {
               std::string_view rest = v;
               do {
                 const auto comma = rest.find(',');
                 const std::string_view name = rest.substr(0, comma);
                 if (name != "asctec" && name != "urg" && name != "camera" && name != "dronecan") {
                   return "unknown device '" + std::string(name) + "' (asctec, urg, camera, dronecan)";
                 }
                 rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
               } while (!rest.empty());
               opt.require = v;
               return {};
             })
      .flag("--check", opt.check,
            "open every device, wait until each answers (--check-timeout S),\n"
            "report each and exit: 0 when all answered, 1 otherwise")
      .number("--check-timeout", opt.check_timeout_s, seconds, "S", "how long --check waits for the devices")
      .off_switch("--no-devices", opt.devices, "run the loops without starting the drivers")
      .text("--gcs", opt.gcs, "udp:HOST[:PORT]|serial:TTY[:BAUD]",
            "the MAVLink v2 ground link to HOST (numeric IPv4; port default 14550)\n"
            "or over a serial radio on TTY (baud default 57600): telemetry out,\n"
            "tracker fixes and signed commands in (firmware/README.md)")
      .text("--gcs-key", opt.gcs_key, "FILE",
            "the vehicle's signing key (64 hex digits, mode 0600): commands must be\n"
            "signed with it; without it every command is denied")
      .count("--gcs-local-port", opt.gcs_local_port, 1, 65535, "PORT",
             "the UDP port the ground link listens on (default: any free one; the ground\n"
             "station learns it from the telemetry, the tracker's station must be told it)")
      .count("--gcs-system-id", opt.gcs_system_id, 1, 250, "N",
             "this vehicle's MAVLink system id: each vehicle on one base-station network\n"
             "needs its own (ground stations use 255 and up)")
      .number("--run-for", opt.run_for_s, seconds, "SECONDS",
              "stop by itself after this long (landing first if it flies; 0: until a signal)")
      .number("--status-period", opt.status_period_s, seconds, "S",
              "print every driver's and loop's status every S seconds (0: never)")
      .epilog(help_epilog());
  if (const auto rc = cl.parse(argc, argv)) return rc;
  if (show_version) {
    print_version();
    return 0;
  }
  if (cl.given("--start-pose")) {
    opt.have_start_pose = true;
    opt.start_x = pose[0];
    opt.start_y = pose[1];
    opt.start_yaw_deg = pose[2];
  }
  if (opt.check && (!opt.devices || opt.start)) {
    return cl.fail("--check", "opens the devices and exits: not with --no-devices or --start");
  }
  if (!opt.gcs_key.empty() && opt.gcs.empty()) return cl.fail("--gcs-key", "needs --gcs udp:HOST[:PORT] or serial:TTY");
  if (cl.given("--gcs-system-id") && opt.gcs.empty()) {
    return cl.fail("--gcs-system-id", "needs --gcs udp:HOST[:PORT] or serial:TTY");
  }
  if (cl.given("--gcs-local-port") && opt.gcs.rfind("udp:", 0) != 0) {
    return cl.fail("--gcs-local-port", "needs --gcs udp:HOST[:PORT]");
  }
  if (opt.start && opt.mission.empty()) return cl.fail("--start", "needs --mission FILE");
  if (!opt.catalog.empty() && opt.camera_calibration.empty()) {
    return cl.fail("--catalog", "needs the camera (--camera-calibration)");
  }
  return std::nullopt;
}

void print_health(const estimation::fusion::FusedEstimate& e) {
  namespace ef = estimation::fusion;
  std::string line;
  for (int i = 0; i < ef::kSourceCount; ++i) {
    const ef::SourceStatus& s = e.sources[static_cast<std::size_t>(i)];
    if (!s.enabled) continue;
    char b[128];
    std::snprintf(b, sizeof b, " %s %s (%llu used)", ef::to_string(static_cast<ef::Source>(i)),
                  s.active ? "in" : ef::to_string(s.reason), static_cast<unsigned long long>(s.used));
    line += b;
  }
  std::fprintf(stderr, "inspection-mav: fusion position %s height %s;%s\n", e.position_valid ? "valid" : "invalid",
               e.height_valid ? "valid" : "invalid", line.c_str());
}

void print_flight(const firmware::FlightStatus& s) {
  std::fprintf(stderr,
               "inspection-mav: flight phase %s%s waypoint %d motors %s (ARM7: %s, link %s, serial switch %s) "
               "position %s %.2f %.2f %.2f, commands %llu sent %llu dropped\n",
               std::string(control::to_string(s.phase)).c_str(), s.armed ? " armed" : "", s.waypoint,
               std::string(control::to_string(s.motors)).c_str(), s.motors_running ? "running" : "off",
               s.link_alive ? "alive" : "silent", s.serial_enabled ? "on" : "off",
               s.position_valid ? "valid" : "invalid", s.x, s.y, s.z,
               static_cast<unsigned long long>(s.commands_sent), static_cast<unsigned long long>(s.commands_dropped));
}

// A report's counters as a table: each count and the text after it, printed
// in order after `head` (a text may end one line and start the next).
struct CountThen {
  std::uint64_t count;
  const char* then;
};
template <std::size_t N>
void print_counts(const char* head, const CountThen (&rows)[N]) {
  std::fputs(head, stderr);
  for (const CountThen& r : rows) std::fprintf(stderr, "%llu%s", static_cast<unsigned long long>(r.count), r.then);
}

// One line per mission event; T in seconds since the image started.
void print_event(const control::MissionEvent& e, hal::TimeNs start) {
  std::fprintf(stderr, "inspection-mav: event %.3f %s phase %s waypoint %d x %.2f y %.2f z %.2f yaw %.1f",
               hal::to_seconds(e.t - start), std::string(control::to_string(e.kind)).c_str(),
               std::string(control::to_string(e.phase)).c_str(), e.waypoint, e.position.x(), e.position.y(),
               e.position.z(), e.yaw * 180.0 / 3.14159265358979323846);
  if (e.kind == control::EventKind::failsafe) {
    char reasons[160];
    control::describe_reasons(e.reasons, reasons, sizeof reasons);
    std::fprintf(stderr, " action %s (%s)", std::string(control::to_string(e.action)).c_str(), reasons);
  }
  std::fputc('\n', stderr);
}

// --check: every device opened and given time to answer; one line each.
template <class Watch>
int run_check(firmware::Topology& topo, firmware::DeviceWatch& watch, hal::Clock& clock, double timeout_s,
              Watch&& watch_devices) {
  const hal::TimeNs deadline = clock.now() + hal::from_seconds(timeout_s);
  for (;;) {
    const hal::TimeNs now = clock.now();
    watch_devices(now);
    bool all = true;
    for (std::size_t i = 0; i < watch.size(); ++i) all = all && watch.answered(i);
    if (all || now >= deadline) break;
    timespec ts{0, 100'000'000};
    nanosleep(&ts, nullptr);
  }
  int answered = 0;
  char line[512];
  for (std::size_t i = 0; i < watch.size(); ++i) {
    drivers::format_status(topo.device_status(i), line, sizeof line);
    const bool ok = watch.answered(i);
    answered += ok ? 1 : 0;
    std::fprintf(stderr, "inspection-mav: check %s %s: %s (%s)\n", topo.device_name(i), topo.device_path(i).c_str(),
                 ok ? "answered" : "DID NOT ANSWER", line);
  }
  topo.stop();
  std::fprintf(stderr, "inspection-mav: check: %d of %zu devices answered within %.1f s\n", answered, watch.size(),
               timeout_s);
  return answered == static_cast<int>(watch.size()) ? 0 : 1;
}

}  // namespace

static int run_program(int argc, char** argv) {
  Options opt;
  if (const auto rc = parse_args(argc, argv, opt)) return *rc;
  // The vehicle description: --vehicle FILE, or the one compiled into the image.
  firmware::TopologyOptions topt;
  if (!opt.vehicle.empty()) {
    auto v = firmware::read_vehicle_description(opt.vehicle);
    if (!v) {
      std::fprintf(stderr, "inspection-mav: %s\n", v.error().message().c_str());
      return 2;
    }
    topt.vehicle = v.value();
  }
  // Its flight section (armed-idle timeout, default take-off height) and battery thresholds into the executive.
  firmware::apply_vehicle(topt.vehicle, topt.executive);
  if (opt.print_config) {
    std::fputs(firmware::vehicle_yaml(topt.vehicle).c_str(), stdout);
    return 0;
  }
  // The mission is read and validated before anything starts.
  control::Mission mission;
  if (!opt.mission.empty()) {
    // Global-frame items are projected through the vehicle description's reference point.
    const hal::kit::Result<control::Mission> m =
        control::load_mission_file(opt.mission, firmware::reference_of(topt.vehicle));
    if (!m) {
      std::fprintf(stderr, "inspection-mav: %s: %s\n", opt.mission.c_str(), m.error().c_str());
      return 2;
    }
    mission = m.value();
  }
  if (!opt.camera_calibration.empty() && opt.camera_calibration != "vehicle") {
    auto c = hal::replay::read_camera_yaml(opt.camera_calibration);
    if (!c) {
      std::fprintf(stderr, "inspection-mav: %s\n", c.error().message().c_str());
      return 1;
    }
    topt.vehicle.camera.calibration = c.value();
  }
  topt.camera = !opt.camera_calibration.empty();
  topt.log_path = opt.log;
  if (!opt.catalog.empty()) {  // with the camera: parse_args refused it without
    topt.catalog_dir = opt.catalog;
    topt.mission_name = opt.mission.empty() ? "none" : std::filesystem::path(opt.mission).stem().string();
  }
  topt.realtime = opt.realtime;
  // The ground link carries the optical tracker's fixes: fuse them.
  topt.tracker = !opt.gcs.empty();
  if (opt.have_start_pose) {
    topt.initialise_at_start = true;
    topt.start_position = Eigen::Vector3d(opt.start_x, opt.start_y, 0.0);
    topt.start_yaw = opt.start_yaw_deg * 3.14159265358979323846 / 180.0;
  }

  // The ground link's address and key are checked before anything starts.
  hal::posix::UdpConfig gcs_udp;
  firmware::GroundLinkConfig gcs_cfg;
  const bool gcs_serial = opt.gcs.rfind("serial:", 0) == 0;
  std::string gcs_tty;
  std::uint32_t gcs_baud = hal::kDefaultRadioBaud;
  if (!opt.gcs.empty()) {
    if (gcs_serial) {
      std::string why;
      if (!hal::parse_serial_spec(opt.gcs.substr(7), gcs_tty, gcs_baud, why)) {
        std::fprintf(stderr, "inspection-mav: --gcs serial:TTY[:BAUD]: %s in '%s'\n", why.c_str(), opt.gcs.c_str());
        return 2;
      }
      gcs_cfg.datagram_boundaries = false;  // a byte stream: frames span reads, the decoder resynchronises
    } else if (opt.gcs.rfind("udp:", 0) != 0 || !hal::posix::parse_udp_address(opt.gcs.c_str() + 4, gcs_udp.peer)) {
      std::fprintf(stderr,
                   "inspection-mav: --gcs needs udp:A.B.C.D[:PORT] (numeric IPv4) or serial:TTY[:BAUD], got '%s'\n",
                   opt.gcs.c_str());
      return 2;
    }
    if (!opt.gcs_key.empty()) {
      std::string why;
      if (!firmware::read_signing_key_file(opt.gcs_key, gcs_cfg.key, why)) {
        std::fprintf(stderr, "inspection-mav: --gcs-key %s\n", why.c_str());
        return 2;
      }
      gcs_cfg.have_key = true;
    }
    gcs_udp.local.port = static_cast<std::uint16_t>(opt.gcs_local_port);
    gcs_cfg.parameters = firmware::vehicle_parameters(topt.vehicle);
    gcs_cfg.system_id = static_cast<std::uint8_t>(opt.gcs_system_id);
    if (topt.vehicle.reference) {
      gcs_cfg.have_reference = true;
      gcs_cfg.reference = *topt.vehicle.reference;
    }
  }

  // Block the signals in every thread; this one takes them.
  sigset_t signals;
  sigemptyset(&signals);
  for (int s : {SIGINT, SIGTERM, SIGUSR1, SIGUSR2}) sigaddset(&signals, s);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  print_version();
  hal::posix::MonotonicClock clock;
  hal::posix::PosixSerialPort asctec_port, urg_port;
  hal::posix::SocketCanBus can_bus;
  firmware::Devices dev;
  dev.asctec = &asctec_port;
  dev.asctec_path = opt.asctec;
  dev.urg = &urg_port;
  dev.urg_path = opt.urg;
  dev.video = &hal::posix::system_video_syscalls();
  dev.camera_path = opt.camera;
  if (!opt.can.empty()) {
    dev.can = &can_bus;
    dev.can_interface = opt.can;
  }
  firmware::Topology topo(clock, dev, topt);
  if (!topo.error().empty()) {
    std::fprintf(stderr, "inspection-mav: %s\n", topo.error().c_str());
    return 1;
  }
  if (!opt.mission.empty()) {
    if (const hal::kit::Status s = topo.flight().load(mission); !s) {
      std::fprintf(stderr, "inspection-mav: %s: %s\n", opt.mission.c_str(), s.error().message().c_str());
      return 2;
    }
    std::fprintf(stderr, "inspection-mav: mission %s loaded: %zu waypoints, take-off to %.1f m%s\n",
                 opt.mission.c_str(), mission.waypoints.size(), mission.takeoff_height,
                 mission.land ? ", land at the end" : "");
  }
  if (opt.devices) {
    topo.start();
  } else {
    topo.start_loops_only();
  }
  std::fprintf(stderr, "inspection-mav: running 2 loops%s; SIGINT or SIGTERM stops\n",
               opt.devices ? (", drivers on " + (opt.asctec.empty() ? topt.vehicle.autopilot.port : opt.asctec) +
                              " and " + (opt.urg.empty() ? topt.vehicle.scanner.port : opt.urg))
                                 .c_str()
                           : ", no drivers");

  // Every device watched; the required ones gate the start.
  firmware::DeviceWatch watch;
  for (std::size_t i = 0; i < topo.device_count(); ++i) {
    const std::string name = topo.device_name(i);
    const bool required = opt.require.empty() ? true : ("," + opt.require + ",").find("," + name + ",") != std::string::npos;
    watch.add(name, topo.device_path(i), required);
  }
  std::vector<std::string> device_lines;
  auto watch_devices = [&](hal::TimeNs now) {
    if (!opt.devices) return;
    device_lines.clear();
    for (std::size_t i = 0; i < topo.device_count(); ++i) watch.update(i, now, topo.device_status(i), device_lines);
    for (const std::string& l : device_lines) std::fprintf(stderr, "inspection-mav: %s\n", l.c_str());
    topo.flight().set_missing_devices(watch.missing_mask());
  };
  if (opt.check) return run_check(topo, watch, clock, opt.check_timeout_s, watch_devices);

  firmware::FlightControl& flight = topo.flight();
  // The ground link, stepped by this thread (the telemetry's one reader and the tracker ring's one producer).
  hal::posix::UdpPort gcs_port;
  hal::posix::PosixSerialPort gcs_radio;
  hal::SerialStreamPort gcs_stream(gcs_radio, clock, gcs_baud);  // frames paced at the radio's rate
  firmware::FlightControlCommands gcs_commands(flight);
  std::optional<firmware::CatalogRevisits> revisits;  // declared before gcs: it outlives the link's pointer
  std::optional<firmware::GroundLink> gcs;
  firmware::RadioWatch radio_watch;  // a serial radio's outages: a log line, a STATUSTEXT once it is back
  std::array<char, 160> radio_line{};
  if (!opt.gcs.empty()) {
    if (gcs_serial) {
      if (const hal::SerialResult r = gcs_radio.open(gcs_tty.c_str(), gcs_baud); !r.ok()) {
        std::fprintf(stderr, "inspection-mav: --gcs %s: %s (%s)\n", opt.gcs.c_str(), hal::to_string(r.error),
                     std::strerror(r.sys_errno));
        topo.stop();
        return 1;
      }
      // A USB radio unplugged and plugged back: the port reopens it (at most once a second, never waiting).
      gcs_stream.reopen(gcs_tty, gcs_baud);
    } else if (const hal::DatagramResult r = gcs_port.open(gcs_udp); !r.ok()) {
      std::fprintf(stderr, "inspection-mav: --gcs: %s (%s)\n", hal::to_string(r.error), std::strerror(r.sys_errno));
      topo.stop();
      return 1;
    }
    hal::DatagramPort& transport = gcs_serial ? static_cast<hal::DatagramPort&>(gcs_stream) : gcs_port;
    gcs.emplace(gcs_cfg, transport, gcs_commands, &topo.tracker_in());
    if (!opt.catalog.empty()) {
      // Returns to a captured image (MAV_CMD_USER_1): the catalog's rows now, each new capture as it is stored.
      payload::catalog::DownCamera camera;
      camera.model = topt.vehicle.camera.calibration;
      camera.T_BS = topt.vehicle.camera.calibration.T_BS;
      auto r = firmware::CatalogRevisits::open(opt.catalog, camera);
      if (!r) {
        std::fprintf(stderr, "inspection-mav: --catalog %s: %s\n", opt.catalog.c_str(), r.error().c_str());
        topo.stop();
        return 1;
      }
      revisits.emplace(std::move(r.value()));
      gcs->set_revisit_planner(&*revisits);
      std::fprintf(stderr, "inspection-mav: ground link revisits over the catalog's %zu images\n", revisits->images());
    }
    if (!opt.mission.empty()) gcs->set_mission(mission);  // what a download returns until an upload replaces it
    // Link loss is a failsafe input from now on (hold, then land; a start waits for the ground station).
    flight.use_base_link();
    const char* commands = gcs_cfg.have_key ? "signed with the key" : "all denied (no --gcs-key)";
    if (gcs_serial) {
      std::fprintf(stderr, "inspection-mav: ground link serial on %s at %u baud as system %u, commands %s\n",
                   gcs_tty.c_str(), static_cast<unsigned>(gcs_baud), static_cast<unsigned>(gcs_cfg.system_id), commands);
    } else {
      std::fprintf(stderr, "inspection-mav: ground link udp to %s from port %u as system %u, commands %s\n",
                   opt.gcs.c_str() + 4, static_cast<unsigned>(gcs_port.local_port()),
                   static_cast<unsigned>(gcs_cfg.system_id), commands);
    }
  }
  const hal::TimeNs start = clock.now();
  const hal::TimeNs stop_at = opt.run_for_s > 0 ? start + hal::from_seconds(opt.run_for_s) : 0;
  const hal::TimeNs status_period = opt.status_period_s > 0 ? hal::from_seconds(opt.status_period_s) : 0;
  hal::TimeNs next_status = status_period ? start + status_period : 0;
  // The start request is repeated each second until the preflight passes.
  bool starting = opt.start;
  hal::TimeNs start_deadline = start + hal::from_seconds(opt.start_timeout_s);
  hal::TimeNs next_start_request = start;
  std::uint32_t refusals_seen = 0;
  std::string last_refusal;
  bool was_armed = false, flew = false, idled = false, left_floor = false;
  const char* stopping = nullptr;  // why it stops, once it is safe to (nullptr: it runs on)
  int exit_status = 0;
  std::uint32_t thread_failures_seen = 0;
  for (;;) {
    const firmware::FlightStatus& st = flight.status();
    const hal::TimeNs now = clock.now();
    watch_devices(now);
    // A worker thread's exception (it said which and what, hal/kit/thread_guard.hpp): stop as on a
    // signal, landing first if it flies. Without the control loop nothing of ours can land it:
    // stop at once, and the ARM7's emergency behaviour takes over as if the process had died.
    if (const std::uint32_t failed = hal::kit::thread_failures(); failed != thread_failures_seen) {
      thread_failures_seen = failed;
      exit_status = hal::kit::kExitInternal;
      if (!stopping) {
        stopping = "a thread failed";
        std::fprintf(stderr, "inspection-mav: a thread failed: stopping%s\n",
                     st.safe_to_exit() ? "" : " (in flight: landing first, exits once disarmed with the motors off)");
      }
      if (topo.control_loop_failed() && !st.safe_to_exit()) {
        std::fprintf(stderr, "inspection-mav: the control loop failed in flight: nothing of ours commands the "
                             "motors any more; the ARM7's emergency behaviour lands (firmware/README.md)\n");
        break;
      }
    }
    if (gcs) {
      const estimation::fusion::FusedEstimate& est = topo.telemetry();
      timespec wall{};
      clock_gettime(CLOCK_REALTIME, &wall);
      const std::int64_t unix_ns = static_cast<std::int64_t>(wall.tv_sec) * hal::kNsPerS + wall.tv_nsec;
      if (firmware::CaptureLink* cap = topo.capture()) {
        payload::catalog::StoredCapture stored;
        while (cap->pop_stored(stored)) {
          gcs->image_captured(firmware::captured_image(stored));
          if (revisits) revisits->add(stored.id, stored.record);
        }
      }
      gcs->step(firmware::ground_link_inputs(st, est, now, unix_ns));
      if (gcs_serial && radio_watch.step(gcs_stream, *gcs, radio_line.data(), radio_line.size())) {
        std::fprintf(stderr, "inspection-mav: %s (%s)\n", radio_line.data(), gcs_tty.c_str());
      }
      if (gcs->last_gcs_heartbeat() != 0) flight.base_heartbeat(gcs->last_gcs_heartbeat());
    }
    // The control loop's events and refusals.
    control::MissionEvent e;
    while (flight.pop_event(e)) {
      print_event(e, start);
      if (gcs && e.kind == control::EventKind::waypoint_reached) gcs->waypoint_reached(e.waypoint);
    }
    if (st.refusals != refusals_seen) {
      refusals_seen = st.refusals;
      const std::string why = st.refusal.data();
      if (st.refused != firmware::FlightRequest::start || why != last_refusal) {
        std::fprintf(stderr, "inspection-mav: %s refused: %s\n", firmware::to_string(st.refused), why.c_str());
      }
      if (st.refused == firmware::FlightRequest::start) last_refusal = why;
    }
    if (st.armed && !was_armed) {
      std::fprintf(stderr, "inspection-mav: flight armed\n");
      starting = false;
      flew = true;
      idled = left_floor = false;
    }
    // --exit-when-landed: the ground station's arm that idled on the floor
    // and disarmed again (its timeout, or a disarm) did not fly: not the end.
    if (st.phase == control::FlightPhase::armed_idle) idled = true;
    if (st.armed && st.phase != control::FlightPhase::arming && st.phase != control::FlightPhase::armed_idle) left_floor = true;
    if (!st.armed && was_armed) {
      std::fprintf(stderr, "inspection-mav: mission ended phase %s waypoints %d\n",
                   std::string(control::to_string(st.phase)).c_str(), st.waypoint + 1);
    }
    was_armed = st.armed;
    if (starting && now >= next_start_request) {
      if (now >= start_deadline) {
        std::fprintf(stderr, "inspection-mav: start refused for %.0f s, giving up: %s\n", opt.start_timeout_s,
                     last_refusal.c_str());
        starting = false;
        stopping = "start refused";
        exit_status = 3;
      } else {
        flight.request(firmware::FlightRequest::start);
        next_start_request = now + hal::kNsPerS;
      }
    }
    if (stop_at && now >= stop_at && !stopping) {
      stopping = "run time elapsed";
      if (st.armed) std::fprintf(stderr, "inspection-mav: run time elapsed in flight: landing first\n");
    }
    if (opt.exit_when_landed && flew && (!idled || left_floor) && !st.armed && st.safe_to_exit()) stopping = "landed";
    if (stopping) {
      starting = false;
      if (st.safe_to_exit()) break;
      flight.request(firmware::FlightRequest::land);  // repeated: a refusal says it is landing already
    }
    if (next_status && now >= next_status) {
      topo.print_status(stderr);
      print_health(topo.telemetry());
      print_flight(st);
      next_status += status_period;
    }

    // Sleep until the next thing to do, at most 100 ms (events, the flight's state; 20 ms: the
    // ground link's step), or a signal.
    timespec ts{0, gcs ? 20'000'000 : 100'000'000};
    const int sig = sigtimedwait(&signals, nullptr, &ts);
    if (sig == SIGINT || sig == SIGTERM) {
      if (!stopping) {
        stopping = strsignal(sig);
        if (!flight.status().safe_to_exit()) {
          std::fprintf(stderr, "inspection-mav: %s in flight: landing; exits once disarmed with the motors off\n",
                       strsignal(sig));
        }
      }
    } else if (sig == SIGUSR2) {
      if (opt.mission.empty()) {
        std::fprintf(stderr, "inspection-mav: SIGUSR2: no mission loaded (--mission FILE)\n");
      } else if (!stopping) {
        starting = true;
        start_deadline = clock.now() + hal::from_seconds(opt.start_timeout_s);
        next_start_request = clock.now();
      }
    } else if (sig == SIGUSR1) {
      flight.request(firmware::FlightRequest::resume);
    }
  }
  topo.stop();
  {
    control::MissionEvent e;
    while (flight.pop_event(e)) print_event(e, start);
  }
  topo.print_status(stderr);
  print_health(topo.telemetry());
  const firmware::FlightStatus& st = flight.status();
  print_flight(st);
  const drivers::urg::UrgStatus us = topo.urg().status();
  const drivers::asctec::AsctecLinkStatus as = topo.asctec().status();
  std::fprintf(stderr,
               "inspection-mav: drivers: urg %s, %llu scans; asctec %llu frames; estimation %llu samples, "
               "log blocks %llu (dropped %llu); control read %llu valid estimates\n",
               drivers::urg::to_string(us.state), static_cast<unsigned long long>(us.scans),
               static_cast<unsigned long long>(as.frames),
               static_cast<unsigned long long>(topo.estimation().counters().samples),
               static_cast<unsigned long long>(topo.estimation().counters().log_blocks),
               static_cast<unsigned long long>(topo.estimation().counters().log_blocks_dropped),
               static_cast<unsigned long long>(st.cycles_position_valid));
  {
    const estimation::loop::LaserWorkerCounters& lc = topo.laser_worker().counters();
    std::fprintf(stderr,
                 "inspection-mav: laser odometer: %llu scans, %llu processed, %llu valid, %llu stale attitude, "
                 "%llu invalid, %llu outputs lost\n",
                 static_cast<unsigned long long>(lc.scans), static_cast<unsigned long long>(lc.processed),
                 static_cast<unsigned long long>(lc.valid), static_cast<unsigned long long>(lc.stale_attitude),
                 static_cast<unsigned long long>(lc.invalid_scans), static_cast<unsigned long long>(lc.output_full));
  }
  if (const auto* cw = topo.camera_worker()) {
    const estimation::loop::GroundCameraCounters& cc = cw->counters();
    std::fprintf(stderr, "inspection-mav: camera odometer: %llu frames, %llu processed, %llu valid, %llu dropped\n",
                 static_cast<unsigned long long>(cc.frames), static_cast<unsigned long long>(cc.processed),
                 static_cast<unsigned long long>(cc.valid), static_cast<unsigned long long>(cc.dropped_no_attitude));
  }
  if (gcs) {
    const firmware::GroundLinkCounters& gc = gcs->counters();
    const CountThen link_rows[] = {
        {gc.datagrams_in, " datagrams in ("},
        {gc.bytes_in, " bytes, "},
        {gc.decode_errors, " decode errors), "},
        {gc.frames_in, " frames in, "},
        {gc.frames_out, " out ("},
        {gc.send_failures, " send failures), "},
        {gc.gcs_heartbeats, gcs->link_alive() ? " gcs heartbeats, link alive, " : " gcs heartbeats, link down, "},
        {gc.fixes, " fixes, "},
        {gc.commands, " commands ("},
        {gc.commands_accepted, " accepted, "},
        {gc.commands_unsigned, " unsigned, "},
        {gc.commands_bad_signature, " bad signature, "},
        {gc.commands_replayed, " replayed)\ninspection-mav: ground link: fixes refused "},
        {gc.fixes_unsigned, " unsigned, "},
        {gc.fixes_bad_signature, " bad signature; commands "},
        {gc.commands_refused, " refused by the flight, "},
        {gc.commands_unanswered, " unanswered, "},
        {gc.commands_busy, " busy\ninspection-mav: ground link rate limits: "},
        {gc.datagrams_rate_limited, " datagrams dropped beyond their sender's budget, "},
        {gc.datagrams_over_budget, " beyond the step's\n"},
    };
    print_counts("inspection-mav: ground link: ", link_rows);
    if (gcs_serial) {
      const hal::SerialStreamCounters& sc = gcs_stream.counters();
      const CountThen serial_rows[] = {
          {sc.bytes_in, " bytes in, "},
          {sc.bytes_out, " out, "},
          {sc.paced_drops, " frames beyond the line's rate dropped, "},
          {sc.short_writes, " cut, "},
          {sc.errors, " i/o errors; the radio went away "},
          {sc.losses, " times, reopened "},
          {sc.reopens, " ("},
          {sc.reopen_attempts, " attempts)\n"},
      };
      print_counts("inspection-mav: ground link serial: ", serial_rows);
    }
  }
  std::fprintf(stderr, "inspection-mav: stopped (%s), all loops joined\n", stopping);
  // A run without its required devices is not a clean stop: each is named (a refused start keeps its 3).
  if (opt.devices) {
    if (const std::string never = watch.never_answered(); !never.empty()) {
      std::fprintf(stderr, "inspection-mav: required devices never answered: %s\n", never.c_str());
      if (exit_status == 0) exit_status = kExitDeviceNeverAnswered;
    }
  }
  return exit_status;
}

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("inspection-mav", [&] { return run_program(argc, argv); });
}
