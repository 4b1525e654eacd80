// hil_tables: the hardware-in-the-loop flight tables of issue 11. Flies a
// mission (default firmware/missions/hold_survey.json) through fly_hil for
// each row (nominal, wind, and each single-source failure) and seed, and
// writes a Markdown table (one line per row) and a CSV (one line per flight).
//
//   hil_tables [--mission FILE] [--rows all|ci|R1,R2,...] [--seeds N] [--fault-seeds N] [--first-seed S]
//              [--jobs J] [--short] [--no-camera] [--md FILE] [--csv FILE] [--check] [--trace DIR]
//              [--publish-through-camera] [--camera-noise S,M,R[,FXY,FYAW]] [--laser-max-speed V]
//
// --seeds N: seeds per row (default 20 without a fault, 10 with one);
//   --fault-seeds N: the rows with a fault only.
// --short: the CI variant: one seed per row. Every row keeps the camera: in
//   the middle of the hold (x 4-13 m) the URG sees too few points to match,
//   and there without the camera only the tracker fixes x-y, so a fault row
//   without it would measure the tracker's occlusions, not its fault.
// --check: exit 1 unless every flight ends as its row expects (the failsafe
//   table's outcome, control/failsafe/failsafe.hpp): see Expect below.
// --trace DIR: each flight's 10 Hz samples (truth, estimate, phase) as DIR/ROW-SEED.csv.
// --publish-through-camera, --camera-noise, --laser-max-speed: a fusion
//   variant flown against the defaults, the first two as fusion_replay's
//   options of the same names set them (HilConfig::configure_fusion; issue
//   17, docs/fusion.md).
// --jobs J: J flights at a time, each in its own forked process (fly_hil
//   owns everything it uses, but a process per flight needs no proof that
//   the drivers and emulators share nothing).
//
// The landing distance is the truth's final x-y against the last
// waypoint's (the executive lands under it); the x-y error is the truth
// against the estimate at the 10 Hz samples where the estimate claims to be
// valid.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "control/failsafe/failsafe.hpp"
#include "control/mission/mission.hpp"
#include "estimation/fusion/noise_model_text.hpp"
#include "firmware/vehicle_description.hpp"
#include "firmware/sim/hil_flight.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/kit/number_text.hpp"

namespace {

using hal::sim::world::FaultKind;
using hal::sim::world::WorldFault;

// What a row's flights must do.
struct Expect {
  bool finish = true;  // fly every waypoint and land at the last one (else: a failsafe landing)
  control::FailsafeAction min_action = control::FailsafeAction::none;  // latched at least this
  control::FailsafeAction max_action = control::FailsafeAction::warn;  // and at most this
  double max_xy_error = 0.5;     // [m] truth vs a valid estimate, at any sample
  double land_tolerance = 0.15;  // [m] finish rows: truth's touchdown vs the last waypoint
  double max_rms = 0.05;         // [m] finish rows only when > 0
};

struct Row {
  std::string name;
  std::string what;
  bool wind = false;
  std::vector<WorldFault> faults;
  Expect expect;
};

// Faults begin this long after the world starts (the warm-up is 3 s): the
// vehicle is between the second and the third waypoint, climbing to 4 m.
constexpr double kFaultAt = 3.0 + 30.0;

std::vector<Row> all_rows() {
  using control::FailsafeAction;
  std::vector<Row> rows;
  rows.push_back({"nominal", "every source", false, {}, {}});
  rows.push_back({"wind", "every source, wind and gusts", true, {}, {}});
  Expect fin_any_rms = {};
  // A lost source: issue 11's bar is the mission finished with the x-y error
  // under 0.5 m. It lands where its estimate says the point is, so its
  // landing is held to that same 0.5 m (the 0.15 m of the rows with every
  // source is still counted in the table's "within 0.15 m" column).
  fin_any_rms.max_rms = 0;
  fin_any_rms.land_tolerance = 0.5;
  rows.push_back({"camera-black", "the lens covered for the rest of the flight", false,
                  {{FaultKind::camera_black, kFaultAt, 0, -1}}, fin_any_rms});
  rows.push_back({"floor-textureless", "the floor a flat grey for the rest of the flight", false,
                  {{FaultKind::floor_textureless, kFaultAt, 0, -1}}, fin_any_rms});
  Expect land_here = {};
  land_here.finish = false;
  land_here.min_action = FailsafeAction::land_here;
  land_here.max_action = FailsafeAction::land_here;
  // The baro keeps the height (the fusion's height stays valid), the camera
  // and the tracker the x-y: the mission goes on.
  rows.push_back({"laser-unplugged", "the URG's cable out for the rest of the flight", false,
                  {{FaultKind::laser_unplugged, kFaultAt, 0, -1}}, fin_any_rms});
  rows.push_back({"tracker-lost", "no tracker fix for the rest of the flight", false,
                  {{FaultKind::tracker_lost, kFaultAt, 0, -1}}, fin_any_rms});
  rows.push_back({"autopilot-corrupt", "10 % of the AscTec link's frames corrupted for 5 s", false,
                  {{FaultKind::autopilot_corrupt, kFaultAt, 5.0, 0.1}}, fin_any_rms});
  // 10 % charge is below the critical voltage under load: land here.
  rows.push_back({"battery-low", "the battery's charge drops to 10 %", false,
                  {{FaultKind::battery_low, kFaultAt, 0, 0.1}}, land_here});
  return rows;
}

// One flight's outcome, fixed-size so a forked child can send it whole.
struct Outcome {
  int row = 0;
  std::uint64_t seed = 0;
  bool camera = false;
  bool started = false;
  bool landed = false;
  bool reached_end = false;
  int waypoints = 0;
  int wall = 0;
  double land_distance = 0;
  double rms = 0;
  double max_error = 0;
  double duration_s = 0;
  double wall_s = 0;
  double max_height = 0;
  control::FlightPhase final_phase = control::FlightPhase::idle;
  control::FailsafeAction latched = control::FailsafeAction::none;
  std::uint32_t reasons = 0;
  bool blind = false;  // went through DescendBlind
  char actions[160] = {};  // the failsafe events, in order, e.g. "land-here(battery-critical)"
  char failure[160] = {};  // empty: as the row expects
};

void append(char* buf, std::size_t size, const std::string& s) {
  const std::size_t n = std::strlen(buf);
  if (n + 1 >= size) return;
  std::snprintf(buf + n, size - n, "%s", s.c_str());
}

std::string judge(const Outcome& o, const Row& row, std::size_t n_waypoints) {
  const Expect& e = row.expect;
  std::ostringstream why;
  if (!o.started) return "did not start";
  if (!o.landed) why << "not landed; ";
  if (o.final_phase != control::FlightPhase::disarmed) why << "ended in " << control::to_string(o.final_phase) << "; ";
  if (o.wall > 0) why << o.wall << " wall contacts; ";
  if (o.max_error >= e.max_xy_error) why << "x-y error " << o.max_error << " m; ";
  if (o.latched < e.min_action || o.latched > e.max_action)
    why << "failsafe " << control::to_string(o.latched) << " (expected " << control::to_string(e.min_action) << ".."
        << control::to_string(e.max_action) << "); ";
  if (e.finish) {
    if (static_cast<std::size_t>(o.waypoints) < n_waypoints) why << "reached " << o.waypoints << " waypoints; ";
    if (o.land_distance > e.land_tolerance) why << "landed " << o.land_distance << " m off; ";
    if (e.max_rms > 0 && o.rms > e.max_rms) why << "x-y rms " << o.rms << " m; ";
  } else if (o.blind) {
    why << "descended blind; ";
  }
  return why.str();
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::string g_trace_dir;  // --trace: each flight's 10 Hz samples as DIR/ROW-SEED.csv
// The fusion variant (--publish-through-camera, --camera-noise).
bool g_publish_through_camera = false;
std::optional<estimation::fusion::NoiseModel> g_camera_noise;
std::optional<double> g_laser_max_speed;              // LaserOdometerConfig::max_speed [m/s]

// --camera-noise: estimation/fusion/noise_model_text.hpp, as fusion_replay's.
std::string parse_camera_noise(std::string_view v) {
  g_camera_noise = estimation::fusion::parse_noise_model(v);
  return g_camera_noise ? std::string() : std::string(estimation::fusion::kNoiseModelSyntax);
}

void configure_fusion(estimation::fusion::FusionConfig& c) {
  if (g_publish_through_camera) c.publish_through_camera = true;
  if (g_camera_noise) estimation::fusion::apply_camera_noise(c, *g_camera_noise);
  if (g_laser_max_speed) c.laser_odometer.max_speed = *g_laser_max_speed;
}

void write_trace(const firmware::sim::HilResult& r, const Row& row, std::uint64_t seed) {
  const std::string path = g_trace_dir + "/" + row.name + "-" + std::to_string(seed) + ".csv";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "hil_tables: cannot write %s\n", path.c_str());
    return;
  }
  std::fprintf(f, "t,x,y,z,est_x,est_y,est_z,valid,phase\n");
  for (const firmware::sim::HilSample& s : r.samples) {
    std::fprintf(f, "%.1f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%s\n", s.t, s.truth.x(), s.truth.y(), s.truth.z(),
                 s.estimate.x(), s.estimate.y(), s.estimate.z(), s.position_valid ? 1 : 0,
                 std::string(control::to_string(s.phase)).c_str());
  }
  std::fclose(f);
}

Outcome fly(const control::Mission& mission, const Row& row, int row_index, std::uint64_t seed, bool camera) {
  Outcome o;
  o.row = row_index;
  o.seed = seed;
  o.camera = camera;
  firmware::sim::HilConfig cfg;
  cfg.seed = seed;
  cfg.wind = row.wind;
  cfg.camera = camera;
  cfg.faults = row.faults;
  if (g_publish_through_camera || g_camera_noise || g_laser_max_speed) cfg.configure_fusion = configure_fusion;
  const auto t0 = std::chrono::steady_clock::now();
  const firmware::sim::HilResult r = firmware::sim::fly_hil(mission, cfg);
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!g_trace_dir.empty()) write_trace(r, row, seed);
  o.started = r.start_error.empty();
  if (!o.started) {
    std::snprintf(o.failure, sizeof o.failure, "start refused: %s", r.start_error.c_str());
    return o;
  }
  o.landed = r.landed;
  o.reached_end = r.reached_end;
  o.waypoints = r.waypoints_reached;
  o.wall = r.wall_collisions;
  o.rms = r.estimate_error_xy_rms;
  o.duration_s = r.duration_s;
  o.max_height = r.max_height;
  o.final_phase = r.final_phase;
  const control::Waypoint& last = mission.waypoints.back();
  if (!r.samples.empty()) {
    const Eigen::Vector3d& end = r.samples.back().truth;
    o.land_distance = std::hypot(end.x() - last.x, end.y() - last.y);
  }
  for (const firmware::sim::HilSample& s : r.samples) {
    if (s.position_valid) o.max_error = std::max(o.max_error, (s.estimate - s.truth).head<2>().norm());
    if (s.phase == control::FlightPhase::descend_blind) o.blind = true;
  }
  for (const control::MissionEvent& e : r.events) {
    if (e.kind == control::EventKind::phase_changed && e.phase == control::FlightPhase::descend_blind) o.blind = true;
    if (e.kind != control::EventKind::failsafe) continue;
    o.latched = std::max(o.latched, e.action);
    o.reasons |= e.reasons;
    char rbuf[128];
    const std::string_view reasons = control::describe_reasons(e.reasons, rbuf, sizeof rbuf);
    std::ostringstream s;
    if (o.actions[0] != '\0') s << ' ';
    s << control::to_string(e.action) << '(' << reasons << ")@" << static_cast<int>(hal::to_seconds(e.t) - 3.0);
    append(o.actions, sizeof o.actions, s.str());
  }
  return o;
}


struct Task {
  int row;
  std::uint64_t seed;
  bool camera;
};

// Runs the tasks, `jobs` forked children at a time; results in task order.
std::vector<Outcome> run_all(const control::Mission& mission, const std::vector<Row>& rows,
                             const std::vector<Task>& tasks, int jobs) {
  std::vector<Outcome> out(tasks.size());
  struct Child {
    pid_t pid;
    int fd;
    std::size_t task;
  };
  std::vector<Child> running;
  std::size_t next = 0, done = 0;
  while (done < tasks.size()) {
    while (next < tasks.size() && static_cast<int>(running.size()) < jobs) {
      int fds[2];
      if (pipe(fds) != 0) {
        std::perror("hil_tables: pipe");
        std::exit(2);
      }
      const pid_t pid = fork();
      if (pid < 0) {
        std::perror("hil_tables: fork");
        std::exit(2);
      }
      if (pid == 0) {
        close(fds[0]);
        const Task& t = tasks[next];
        const Outcome o = fly(mission, rows[static_cast<std::size_t>(t.row)], t.row, t.seed, t.camera);
        const char* p = reinterpret_cast<const char*>(&o);
        std::size_t left = sizeof o;
        while (left > 0) {
          const ssize_t w = write(fds[1], p, left);
          if (w <= 0) _exit(3);
          p += w;
          left -= static_cast<std::size_t>(w);
        }
        _exit(0);
      }
      close(fds[1]);
      running.push_back({pid, fds[0], next});
      ++next;
    }
    int status = 0;
    const pid_t pid = wait(&status);
    if (pid < 0) {
      std::perror("hil_tables: wait");
      std::exit(2);
    }
    for (std::size_t i = 0; i < running.size(); ++i) {
      if (running[i].pid != pid) continue;
      Outcome o;
      char* p = reinterpret_cast<char*>(&o);
      std::size_t got = 0;
      while (got < sizeof o) {
        const ssize_t r = read(running[i].fd, p + got, sizeof o - got);
        if (r <= 0) break;
        got += static_cast<std::size_t>(r);
      }
      close(running[i].fd);
      const Task& t = tasks[running[i].task];
      if (got != sizeof o || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        o = Outcome{};
        o.row = t.row;
        o.seed = t.seed;
        o.camera = t.camera;
        std::snprintf(o.failure, sizeof o.failure, "the flight's process died (status %d)", status);
      }
      out[running[i].task] = o;
      std::fprintf(stderr, "hil_tables: %s seed %llu: %s, %d waypoints, land %.3f m, rms %.3f m, max %.3f m, %s %s (%.0f s)\n",
                   rows[static_cast<std::size_t>(t.row)].name.c_str(), static_cast<unsigned long long>(t.seed),
                   std::string(control::to_string(o.final_phase)).c_str(), o.waypoints, o.land_distance, o.rms,
                   o.max_error, o.actions, o.failure, o.wall_s);
      running.erase(running.begin() + static_cast<long>(i));
      ++done;
      break;
    }
  }
  return out;
}

}  // namespace

static int run_program(int argc, char** argv) {
  std::string mission_path = MAV_DEFAULT_MISSION;
  std::string rows_arg = "all", md_path, csv_path;
  int seeds = 0, fault_seeds = 0, jobs = 1;
  std::uint64_t first_seed = 1;
  bool short_run = false, no_camera = false, check = false;
  const std::vector<Row> rows = all_rows();
  std::string row_names;
  for (const Row& r : rows) row_names += (row_names.empty() ? "" : " ") + r.name;
  constexpr std::uint64_t kMaxCount = 1'000'000;
  hal::kit::CommandLine cl("hil_tables",
                           "The flight tables of issue 11: every row and seed through fly_hil (the simulated world\n"
                           "behind the device emulators), a Markdown table and a CSV (scripts/flight-tables).");
  cl.text("--mission", mission_path, "FILE", "the mission flown")
      .value("--rows", "all|ci|R1,R2,...", "the rows flown (ci: all, one seed each); rows: " + row_names,
             [&](std::string_view v) -> std::string {
               rows_arg = v;
               if (v == "all" || v == "ci") return {};
               for (const std::string& name : split(rows_arg)) {
                 if (std::none_of(rows.begin(), rows.end(), [&](const Row& r) { return r.name == name; })) {
                   return "no row '" + name + "' (rows: " + row_names + ")";
                 }
               }
               return {};
             })
      .count("--seeds", seeds, 1, kMaxCount, "N", "seeds per row (default 20 without a fault, 10 with one)")
      .hide_default()
      .count("--fault-seeds", fault_seeds, 1, kMaxCount, "N", "seeds per row with a fault (default: as --seeds)")
      .hide_default()
      .count("--first-seed", first_seed, 0, hal::kit::CommandLine::kNoLimit, "S", "the first seed of each row")
      .count("--jobs", jobs, 1, 1024, "J", "flights at once, each in a process of its own")
      .flag("--short", short_run, "the CI variant: one seed per row (unless --seeds)")
      .flag("--no-camera", no_camera, "fly without the ground camera")
      .output_file("--md", md_path, "FILE", "the Markdown table")
      .output_file("--csv", csv_path, "FILE", "one line per flight")
      .flag("--check", check, "exit 1 unless every flight ends as its row expects (the failsafe table's outcome)")
      .output_dir("--trace", g_trace_dir, "DIR", "each flight's 10 Hz samples as DIR/ROW-SEED.csv")
      .flag("--publish-through-camera", g_publish_through_camera,
            "predict the published estimate through the camera increments already\n"
            "queued (FusionConfig::publish_through_camera on)")
      .value("--camera-noise", "S,M,R[,FXY,FYAW]",
             "the camera odometer's noise model in the fusion: covariance scale,\n"
             "sigma per metre moved, per radian turned, and the floor sigmas (m, rad)",
             parse_camera_noise)
      .value("--laser-max-speed", "V",
             "the laser odometer refuses increments faster than V m/s and predicts\n"
             "no faster (LaserOdometerConfig::max_speed; default off)",
             [](std::string_view v) -> std::string {
               const auto x = hal::kit::parse_double(v);
               if (!x || !(*x > 0.0) || !std::isfinite(*x)) return "needs a speed > 0 [m/s]";
               g_laser_max_speed = *x;
               return {};
             })
      .epilog("Exit status: 0 done, 1 the mission could not be read (or --check found a flight that did not\n"
              "end as expected), 2 bad arguments, 70 an internal error.");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  if (!g_trace_dir.empty() && ::mkdir(g_trace_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "hil_tables: cannot make %s: %s\n", g_trace_dir.c_str(), std::strerror(errno));
    return 1;
  }
  const hal::kit::Result<control::Mission> parsed =
      control::load_mission_file(mission_path, firmware::reference_of(firmware::builtin_vehicle()));
  if (!parsed) {
    std::fprintf(stderr, "hil_tables: %s: %s\n", mission_path.c_str(), parsed.error().c_str());
    return 1;
  }
  const control::Mission& mission = parsed.value();
  if (mission.waypoints.empty()) {
    std::fprintf(stderr, "hil_tables: %s: no waypoints\n", mission_path.c_str());
    return 1;
  }

  std::vector<int> chosen;
  if (rows_arg == "all" || rows_arg == "ci") {
    for (std::size_t i = 0; i < rows.size(); ++i) chosen.push_back(static_cast<int>(i));
  } else {
    for (const std::string& name : split(rows_arg)) {
      const auto it = std::find_if(rows.begin(), rows.end(), [&](const Row& r) { return r.name == name; });
      chosen.push_back(static_cast<int>(it - rows.begin()));
    }
  }
  if (rows_arg == "ci") short_run = true;
  std::vector<Task> tasks;
  for (const int r : chosen) {
    const Row& row = rows[static_cast<std::size_t>(r)];
    // The issue's counts: 20 seeds without a fault, 10 with one.
    int n = seeds > 0 ? seeds : (row.faults.empty() ? 20 : 10);
    if (!row.faults.empty() && fault_seeds > 0) n = fault_seeds;
    if (short_run && seeds <= 0) n = 1;
    const bool camera = !no_camera;
    for (int s = 0; s < n; ++s) tasks.push_back({r, first_seed + static_cast<std::uint64_t>(s), camera});
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Outcome> outcomes = run_all(mission, rows, tasks, jobs);
  const double wall_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The CSV: one line per flight.
  std::FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "w");
  if (!csv_path.empty() && csv == nullptr) {
    std::fprintf(stderr, "hil_tables: cannot write %s\n", csv_path.c_str());
    return 2;
  }
  if (csv != nullptr) {
    std::fprintf(csv,
                 "row,seed,camera,landed,reached_end,final_phase,waypoints,wall_contacts,land_distance_m,xy_rms_m,"
                 "max_xy_error_m,latched,failsafe_events,flight_s,wall_s,verdict\n");
  }
  std::map<int, std::vector<const Outcome*>> by_row;
  int failed = 0;
  std::vector<std::string> verdicts(outcomes.size());
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const Outcome& o = outcomes[i];
    const Row& row = rows[static_cast<std::size_t>(o.row)];
    verdicts[i] = o.failure[0] != '\0' ? std::string(o.failure) : judge(o, row, mission.waypoints.size());
    if (!verdicts[i].empty()) ++failed;
    by_row[o.row].push_back(&o);
    if (csv != nullptr) {
      std::fprintf(csv, "%s,%llu,%d,%d,%d,%s,%d,%d,%.4f,%.4f,%.4f,%s,\"%s\",%.1f,%.1f,\"%s\"\n", row.name.c_str(),
                   static_cast<unsigned long long>(o.seed), o.camera ? 1 : 0, o.landed ? 1 : 0, o.reached_end ? 1 : 0,
                   std::string(control::to_string(o.final_phase)).c_str(), o.waypoints, o.wall, o.land_distance, o.rms,
                   o.max_error, std::string(control::to_string(o.latched)).c_str(), o.actions, o.duration_s, o.wall_s,
                   verdicts[i].empty() ? "ok" : verdicts[i].c_str());
    }
  }
  if (csv != nullptr) std::fclose(csv);

  // The Markdown table: one line per row.
  std::ostringstream md;
  md << "| row | camera | seeds | as expected | landed | finished | within 0.15 m | wall contacts | x-y rms mean / max [m] "
        "| max x-y error [m] | final phases | failsafe actions |\n";
  md << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& [r, list] : by_row) {
    const Row& row = rows[static_cast<std::size_t>(r)];
    int ok = 0, landed = 0, finished = 0, within = 0, wall = 0, cams = 0;
    double rms_sum = 0, rms_max = 0, err_max = 0;
    std::map<std::string, int> phases, actions;
    for (const Outcome* o : list) {
      const std::size_t i = static_cast<std::size_t>(o - outcomes.data());
      if (verdicts[i].empty()) ++ok;
      if (o->landed) ++landed;
      if (o->reached_end && static_cast<std::size_t>(o->waypoints) >= mission.waypoints.size()) ++finished;
      if (o->landed && o->land_distance <= 0.15) ++within;
      if (o->camera) ++cams;
      wall += o->wall;
      rms_sum += o->rms;
      rms_max = std::max(rms_max, o->rms);
      err_max = std::max(err_max, o->max_error);
      ++phases[std::string(control::to_string(o->final_phase))];
      std::string a = control::to_string(o->latched).data();
      if (o->reasons != 0) {
        char buf[128];
        a += " (" + std::string(control::describe_reasons(o->reasons, buf, sizeof buf)) + ")";
      }
      if (o->blind) a += " via descend-blind";
      ++actions[a];
    }
    const int n = static_cast<int>(list.size());
    auto counts = [](const std::map<std::string, int>& m) {
      std::string s;
      for (const auto& [k, v] : m) s += (s.empty() ? "" : ", ") + k + " " + std::to_string(v);
      return s;
    };
    char rms[64], err[32];
    std::snprintf(rms, sizeof rms, "%.3f / %.3f", n ? rms_sum / n : 0.0, rms_max);
    std::snprintf(err, sizeof err, "%.3f", err_max);
    md << "| " << row.name << " | " << (cams == n ? "on" : cams == 0 ? "off" : "some") << " | " << n << " | " << ok
       << " of " << n << " | " << landed << " | " << finished << " | " << within << " | " << wall << " | " << rms
       << " | " << err << " | " << counts(phases) << " | " << counts(actions) << " |\n";
  }
  md << "\nRows: ";
  for (const auto& [r, list] : by_row) {
    const Row& row = rows[static_cast<std::size_t>(r)];
    md << "`" << row.name << "` " << row.what << (row.faults.empty() ? "" : " (from 30 s after the start)")
       << "; ";
  }
  md << "\n\n" << outcomes.size() << " flights, " << failed << " not as expected, " << static_cast<int>(wall_total)
     << " s wall time with " << jobs << " job" << (jobs > 1 ? "s" : "") << ".\n";
  if (failed > 0) {
    md << "\nNot as expected:\n";
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      if (verdicts[i].empty()) continue;
      md << "- " << rows[static_cast<std::size_t>(outcomes[i].row)].name << " seed " << outcomes[i].seed << ": "
         << verdicts[i] << (outcomes[i].actions[0] ? std::string(" [") + outcomes[i].actions + "]" : "") << "\n";
    }
  }
  if (!md_path.empty()) {
    std::FILE* f = std::fopen(md_path.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "hil_tables: cannot write %s\n", md_path.c_str());
      return 2;
    }
    std::fputs(md.str().c_str(), f);
    std::fclose(f);
  }
  std::fputs(md.str().c_str(), stdout);
  return check && failed > 0 ? 1 : 0;
}

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("hil_tables", [&] { return run_program(argc, argv); });
}
