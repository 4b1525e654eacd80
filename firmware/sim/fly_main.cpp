// fly: flies a mission file in hardware-in-the-loop simulation (the flight
// image's topology with its real drivers on the simulated world, lockstep on
// virtual time: firmware/sim/hil_flight.hpp) and writes a report folder.
// `fly --help` says the arguments, the report's files and the exit codes.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "control/mission/mission.hpp"
#include "firmware/vehicle_description.hpp"
#include "firmware/build_info.hpp"
#include "firmware/sim/flight_plot.hpp"
#include "firmware/sim/fly_report.hpp"
#include "firmware/sim/hil_flight.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/kit/number_text.hpp"

namespace {

namespace fs = firmware::sim;
namespace world = hal::sim::world;

constexpr int kExitUsage = 2;
constexpr int kExitInternal = hal::kit::kExitInternal;

constexpr const char* kAbout =
    "Flies the mission in hardware-in-the-loop simulation: the flight image's topology (the URG,\n"
    "AscTec and camera drivers over their wire protocols, the estimation loop with the camera\n"
    "odometer, the control loop with the mission) on the simulated 20 x 15 x 12 m hold, lockstep on\n"
    "virtual time. Same seed and options: the same flight, byte for byte in flight.csv.";

// What the report holds and what the exit status means, after the options.
std::string epilog() {
  char b[1024];
  std::snprintf(b, sizeof b,
                "Writes into DIR: flight.csv (10 Hz truth, estimate, reference, phase, sources, battery),\n"
                "events.csv, captures.csv (pose-tagged capture requests), timing.txt (each lockstep step's wall\n"
                "time p50/p99/max), summary.txt, plot.png and, with the camera, catalog/ (each capture request's\n"
                "rendered frame with its pose, replaced at each run; build/host/bin/mav-catalog DIR/catalog list)\n"
                "and report.html (the surveyor's report, static, no server; its PNGs in report_images/).\n"
                "Progress: one updating line on stderr (a line every 10 simulated seconds when not a terminal).\n"
                "The report's git revision: $MAV_GIT_REVISION if set, else the build's (as configured).\n"
                "Exit status:\n"
                "   0  %s\n"
                "   2  %s (the item and field named)\n"
                "   3  %s\n"
                "   4  %s\n"
                "  70  %s",
                fs::exit_meaning(0), fs::exit_meaning(2), fs::exit_meaning(3), fs::exit_meaning(4),
                fs::exit_meaning(70));
  return b;
}

// "laser-unplugged@20+5", "battery-low@30=0.08". T since the start request;
// the world counts from its own start, warm_up_s earlier. Empty, or what is wrong.
std::string parse_fault(const std::string& spec, double warm_up_s, world::WorldFault& f) {
  const auto at = spec.find('@');
  if (at == std::string::npos || at == 0) return "expected KIND@T[+DURATION][=VALUE]";
  std::string kind = spec.substr(0, at);
  for (char& c : kind) {
    if (c == '_') c = '-';
  }
  bool known = false;
  std::string kinds;
  for (int k = 0; k <= static_cast<int>(world::FaultKind::autopilot_unplugged); ++k) {
    const auto fk = static_cast<world::FaultKind>(k);
    kinds += std::string(kinds.empty() ? "" : ", ") + world::to_string(fk);
    if (kind == world::to_string(fk)) {
      f.kind = fk;
      known = true;
    }
  }
  if (!known) return "unknown fault kind '" + kind + "' (" + kinds + ")";
  std::string rest = spec.substr(at + 1);
  std::string value, duration;
  if (const auto eq = rest.find('='); eq != std::string::npos) {
    value = rest.substr(eq + 1);
    rest.resize(eq);
    const auto v = hal::kit::parse_double(value);
    if (!v || *v < 0) return "bad VALUE '" + value + "' (a number >= 0)";
    f.value = *v;
  }
  if (const auto plus = rest.find('+'); plus != std::string::npos) {
    duration = rest.substr(plus + 1);
    rest.resize(plus);
    const auto d = hal::kit::parse_double(duration);
    if (!d || *d <= 0) return "bad DURATION '" + duration + "' (seconds > 0)";
    f.duration_s = *d;
  }
  const auto t = hal::kit::parse_double(rest);
  if (!t || *t < 0) return "bad time T '" + rest + "' (seconds >= 0 after the start request)";
  f.at_s = *t + warm_up_s;
  return {};
}

// Creates dir and proves a file can be written there. Empty, or why not.
std::string check_writable(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create '" + dir + "': " + ec.message();
  const std::string probe = dir + "/.fly-write-check";
  {
    std::ofstream f(probe);
    f << "x";
    f.close();
    if (!f) return "cannot write into '" + dir + "'";
  }
  std::filesystem::remove(probe, ec);
  return {};
}

struct Progress {
  bool tty = false;
  bool printed = false;
  double next_plain = 0;
  void operator()(const fs::HilProgress& p) {
    if (!tty && p.sim_s + 1e-9 < next_plain) return;
    next_plain = p.sim_s + 10.0;
    const double rt = p.wall_s > 0 ? p.sim_s / p.wall_s : 0;
    const int wp = p.waypoint >= 0 ? p.waypoint + 1 : 0;
    std::fprintf(stderr, "%st=%.1f s  phase %s  wp %d/%d  %.2f %.2f %.2f  rt %.1fx%s", tty ? "\r" : "", p.t,
                 std::string(control::to_string(p.phase)).c_str(), wp, p.waypoints, p.truth.x(), p.truth.y(),
                 p.truth.z(), rt, tty ? "\033[K" : "\n");
    std::fflush(stderr);
    printed = true;
  }
  void finish() {
    if (tty && printed) std::fputc('\n', stderr);
  }
};

fs::PlotInput plot_input(const control::Mission& mission, const fs::HilResult& r, const fs::HilConfig& cfg,
                         const fs::FlyRunInfo& info) {
  fs::PlotInput in;
  in.title = "fly " + info.mission_name + "  seed " + std::to_string(info.seed) + "  options " +
             (info.options.empty() ? std::string("(none)") : "'" + info.options + "'") + "  git " + info.git_revision;
  const fs::FlyOutcome o = fs::classify(mission, r);
  char b[320];
  std::snprintf(b, sizeof b, "%s (exit %d); waypoints %d/%zu, captures %u, wall contacts %d, hard floor %d",
                fs::to_string(o), fs::exit_code(o), r.waypoints_reached, mission.waypoints.size(), r.captures,
                r.wall_collisions, r.floor_collisions);
  in.legend = b;
  std::snprintf(b, sizeof b,
                "estimate - truth vs t (fused, hardware in the loop): blue x-y (rms %.3f m while valid), red |z|;"
                " red ticks: position invalid",
                r.estimate_error_xy_rms);
  in.error_title = b;
  const hal::sim::world::SimWorldConfig wc = fs::world_config_for(cfg);
  in.hold_min = wc.vehicle.hold.min;
  in.hold_max = wc.vehicle.hold.max;
  in.fence_margin = control::ExecutiveConfig{}.failsafe.fence.margin;
  in.start_x = cfg.start_x;
  in.start_y = cfg.start_y;
  in.start_ns = r.start_ns;
  in.events = r.events;
  in.collisions = r.collisions;
  for (const world::WorldFault& f : cfg.faults) {
    fs::PlotSpan sp;
    sp.t0 = f.at_s - cfg.warm_up_s;
    sp.t1 = f.duration_s > 0 ? sp.t0 + f.duration_s : -1;
    sp.label = world::to_string(f.kind);
    in.spans.push_back(sp);
  }
  in.fusion = true;
  in.samples.reserve(r.samples.size());
  for (const fs::HilSample& s : r.samples) {
    fs::PlotSample p;
    p.t = s.t;
    p.truth = s.truth;
    p.estimate = s.estimate;
    p.reference = s.reference;
    p.phase = s.phase;
    p.position_valid = s.position_valid;
    p.sources_enabled = s.sources_enabled;
    p.sources_active = s.sources_active;
    in.samples.push_back(p);
  }
  return in;
}

int run(int argc, char** argv) {
  std::string mission_path, out, catalog_arg;
  fs::HilConfig cfg;
  bool no_camera = false;
  std::vector<std::string> fault_specs;  // as given, for the warning about one that never fired
  hal::kit::CommandLine cl("fly", kAbout);
  cl.positional("MISSION", mission_path, "the mission (.json or .plan), one per flight")
      .count("--seed", cfg.seed, 0, hal::kit::CommandLine::kNoLimit, "N", "the world's seed")
      .flag("--wind", cfg.wind, "wind, turbulence and gusts")
      .repeated("--fault", "KIND@T[+DURATION][=VALUE]",
                "T and DURATION in s after the start request\n"
                "(no DURATION: to the end); KIND: camera-black, floor-textureless[=GREY],\n"
                "laser-unplugged, tracker-lost, autopilot-corrupt[=FRACTION], battery-low[=CHARGE],\n"
                "serial-switch-off, autopilot-unplugged ('_' for '-' accepted)",
                [&cfg, &fault_specs](std::string_view v) -> std::string {
                  world::WorldFault f;
                  if (std::string why = parse_fault(std::string(v), cfg.warm_up_s, f); !why.empty()) return why;
                  cfg.faults.push_back(f);
                  fault_specs.emplace_back(v);
                  return {};
                })
      .flag("--no-camera", no_camera, "no camera and no camera odometer (faster)")
      .output_dir("--out", out, "DIR", "the report folder (default build/fly/<mission name>)")
      .number("--duration", cfg.max_duration_s, hal::kit::Bounds::above(0), "S",
              "longest flight after the start request [s]")
      .output_dir("--catalog", catalog_arg, "DIR",
                  "store the captures into this catalog, kept and added to (a revisit's beside the\n"
                  "first flight's: the report shows both), instead of a new DIR/catalog")
      .epilog(epilog());
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  if (no_camera) cfg.camera = false;
  // The flight's options for the report's title, in the order given; where
  // the report and the images go is not how the flight flies.
  std::string options;
  for (const hal::kit::CommandLine::Given& g : cl.given_in_order()) {
    if (g.name == "--out" || g.name == "--catalog") continue;
    options += (options.empty() ? "" : " ") + g.name + (g.value.empty() ? "" : " " + g.value);
  }
  const hal::kit::Result<control::Mission> parsed =
      control::load_mission_file(mission_path, firmware::reference_of(firmware::builtin_vehicle()));
  if (!parsed) {
    std::fprintf(stderr, "fly: %s: %s\n", mission_path.c_str(), parsed.error().c_str());
    return kExitUsage;
  }
  fs::FlyRunInfo info;
  info.mission_path = mission_path;
  info.mission_name = std::filesystem::path(mission_path).stem().string();
  info.options = options;
  info.seed = cfg.seed;
  // The build's revision is the one CMake saw when it configured; scripts/fly
  // passes the tree's revision now (MAV_GIT_REVISION), which is the one flown.
  const char* rev = std::getenv("MAV_GIT_REVISION");
  info.git_revision = rev != nullptr && rev[0] != '\0' ? rev : firmware::kGitRevision;
  if (out.empty()) out = "build/fly/" + info.mission_name;
  if (const std::string why = check_writable(out); !why.empty()) {
    std::fprintf(stderr, "fly: --out: %s\n", why.c_str());
    return kExitUsage;
  }

  if (!catalog_arg.empty() && !cfg.camera) return cl.fail("--catalog", "needs the camera (without --no-camera)");
  if (!catalog_arg.empty()) {
    cfg.catalog_dir = catalog_arg;  // kept and added to: a revisit's images beside the first flight's
    cfg.mission_name = info.mission_name;
  } else if (cfg.camera) {
    // The flight's images: a catalog of this flight only (a previous run's into the same folder goes).
    const std::filesystem::path catalog = std::filesystem::path(out) / "catalog";
    std::error_code ec;
    std::filesystem::remove_all(catalog, ec);
    if (ec) {
      std::fprintf(stderr, "fly: --out: cannot remove the old %s: %s\n", catalog.c_str(), ec.message().c_str());
      return kExitUsage;
    }
    cfg.catalog_dir = catalog.string();
    cfg.mission_name = info.mission_name;
  }
  Progress progress;
  progress.tty = isatty(STDERR_FILENO) != 0;
  cfg.progress = [&progress](const fs::HilProgress& p) { progress(p); };
  const fs::HilResult r = fs::fly_hil(parsed.value(), cfg);
  progress.finish();

  const fs::FlyOutcome outcome = fs::classify(parsed.value(), r);
  if (outcome == fs::FlyOutcome::refused) {
    std::fprintf(stderr, "fly: %s: refused before arming: %s\n", mission_path.c_str(), r.start_error.c_str());
    return fs::exit_code(outcome);
  }
  if (const std::string failed = fs::write_report_files(out, parsed.value(), r, info); !failed.empty()) {
    std::fprintf(stderr, "fly: could not write %s\n", failed.c_str());
    return kExitInternal;
  }
  if (!fs::write_flight_plot(out + "/plot.png", parsed.value(), plot_input(parsed.value(), r, cfg, info))) {
    std::fprintf(stderr, "fly: could not write %s/plot.png\n", out.c_str());
    return kExitInternal;
  }
  if (r.catalog) {
    if (const hal::kit::Status s = fs::write_survey_report(out, parsed.value(), r, info, cfg); !s) {
      std::fprintf(stderr, "fly: the surveyor's report: %s\n", s.error().c_str());
      return kExitInternal;
    }
  }
  std::fputs(fs::summary_txt(parsed.value(), r, info).c_str(), stdout);
  for (std::size_t i = 0; i < cfg.faults.size(); ++i) {  // a fault timed after the end is named, not dropped
    if (cfg.faults[i].at_s - cfg.warm_up_s > r.duration_s) {
      std::fprintf(stderr, "fly: warning: --fault %s never fired: the flight ended at %.1f s\n", fault_specs[i].c_str(),
                   r.duration_s);
    }
  }
  std::printf("wrote %s/{summary.txt,flight.csv,events.csv,captures.csv,timing.txt,plot.png%s}\n", out.c_str(),
              r.catalog ? ",report.html,report_images/" : "");
  if (r.catalog) std::printf("images in the catalog %s\n", cfg.catalog_dir.c_str());
  return fs::exit_code(outcome);
}

}  // namespace

// Any exception during the work: one line and exit 70, never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("fly", [&] { return run(argc, argv); });
}
