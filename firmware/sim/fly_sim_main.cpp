// fly_sim: flies a mission file in simulation and writes what happened.
//
//   fly_sim MISSION.plan|MISSION.json [--estimator fusion|truth] [--wind] [--seed N] [--out DIR]
//           [--fault KIND@T[=VALUE]]...   (main()'s declarations, --help)
//
// --estimator: what the controller flies on: the estimation loop fed by the
// simulated sensors (fusion, the default: issue 11), or the simulated truth
// plus noise (truth).
// --fault schedules a fault T seconds after the start, to see a failsafe:
// position-lost, position-degraded=SIGMA, height-lost, autopilot-link-lost,
// base-link-lost, battery-drain=CHARGE (new state of charge 0..1); with the
// fusion also laser-unplugged and tracker-lost (sensor faults).
//
// Writes into DIR (default: fly-sim-out): flight.csv (20 Hz: truth, estimate,
// reference, attitude, commands, battery, phase, the estimate's flags and
// sources in use), truth.tum (TUM trajectory of
// the truth), events.csv (phase changes, waypoints, pose-tagged captures,
// warnings, failsafe), plot.png (x-y and z vs t, plan against flown path).
// Exit status (the mission's outcome, as scripts/fly's): 0 the mission was
// completed (every waypoint held, no failsafe) and the vehicle landed and
// disarmed without a wall, ceiling or hard floor contact; 2 the arguments or
// the mission were refused before take-off; 3 a failsafe landing (landed and
// disarmed, the mission not completed); 4 a contact, or the vehicle did not
// land and disarm; 1 the outputs could not be written; 70 an internal error.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "control/mission/mission.hpp"
#include "firmware/build_info.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/kit/number_text.hpp"
#include "firmware/sim/flight_plot.hpp"
#include "firmware/sim/sim_flight.hpp"

namespace {

// "height-lost@12", "battery-drain@20=0.05".
bool parse_fault(const std::string& spec, firmware::sim::Fault& f) {
  using K = firmware::sim::Fault::Kind;
  const auto at = spec.find('@');
  if (at == std::string::npos) return false;
  const std::string kind = spec.substr(0, at);
  const auto eq = spec.find('=', at);
  const auto t = hal::kit::parse_double(spec.substr(at + 1, eq == std::string::npos ? std::string::npos : eq - at - 1));
  if (!t || *t < 0) return false;
  f.at_s = *t;
  if (eq != std::string::npos) {
    const auto v = hal::kit::parse_double(spec.substr(eq + 1));
    if (!v) return false;
    f.value = *v;
  }
  if (kind == "position-lost") {
    f.kind = K::position_lost;
  } else if (kind == "position-degraded") {
    f.kind = K::position_degraded;
    if (eq == std::string::npos) f.value = 1.0;
  } else if (kind == "height-lost") {
    f.kind = K::height_lost;
  } else if (kind == "autopilot-link-lost") {
    f.kind = K::autopilot_link_lost;
  } else if (kind == "base-link-lost") {
    f.kind = K::base_link_lost;
  } else if (kind == "battery-drain") {
    f.kind = K::battery_drain;
    if (eq == std::string::npos) f.value = 0.05;
  } else if (kind == "laser-unplugged") {
    f.kind = K::laser_unplugged;
  } else if (kind == "tracker-lost") {
    f.kind = K::tracker_lost;
  } else if (kind == "pilot-takeover") {
    f.kind = K::pilot_takeover;
    if (eq == std::string::npos) f.value = 5.0;
  } else {
    return false;
  }
  return true;
}

bool write_outputs(const std::string& dir, const control::Mission& mission, const firmware::sim::FlightResult& r,
                   const firmware::sim::SimFlightConfig& cfg, const std::string& title) {
  std::error_code ec;  // the command line checked that the parent is a writable directory
  std::filesystem::create_directory(dir, ec);
  if (ec) {
    std::cerr << "fly_sim: cannot make " << dir << ": " << ec.message() << "\n";
    return false;
  }
  {
    std::ofstream f(dir + "/flight.csv");
    f << "t,x,y,z,est_x,est_y,est_z,ref_x,ref_y,ref_z,roll,pitch,yaw,cmd_roll,cmd_pitch,cmd_thrust,battery_v,phase,"
         "position_valid,height_valid,position_sigma,sources\n";
    char line[640];
    for (const auto& s : r.samples) {
      std::string sources;
      for (int i = 0; i < estimation::fusion::kSourceCount; ++i) {
        const auto src = static_cast<estimation::fusion::Source>(i);
        if ((s.sources & firmware::sim::source_bit(src)) == 0) continue;
        if (!sources.empty()) sources += '+';
        sources += estimation::fusion::to_string(src);
      }
      std::snprintf(line, sizeof line,
                    "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.3f,%s,%d,%d,%.4f,%s\n",
                    s.t, s.truth.x(), s.truth.y(), s.truth.z(), s.estimate.x(), s.estimate.y(), s.estimate.z(),
                    s.reference.x(), s.reference.y(), s.reference.z(), s.roll, s.pitch, s.yaw, s.cmd_roll, s.cmd_pitch,
                    s.cmd_thrust, s.battery_voltage, std::string(control::to_string(s.phase)).c_str(),
                    s.position_valid ? 1 : 0, s.height_valid ? 1 : 0, s.position_sigma, sources.c_str());
      f << line;
    }
  }
  {
    std::ofstream f(dir + "/truth.tum");
    f << "# timestamp tx ty tz qx qy qz qw (simulated truth)\n";
    char line[256];
    for (const auto& s : r.samples) {
      // q = qz(yaw) * qy(pitch) * qx(roll), for R = Rz Ry Rx.
      const double cr = std::cos(s.roll / 2), sr = std::sin(s.roll / 2), cp = std::cos(s.pitch / 2),
                   sp = std::sin(s.pitch / 2), cy = std::cos(s.yaw / 2), sy = std::sin(s.yaw / 2);
      const double qw = cy * cp * cr + sy * sp * sr, qx = cy * cp * sr - sy * sp * cr,
                   qy = cy * sp * cr + sy * cp * sr, qz = sy * cp * cr - cy * sp * sr;
      std::snprintf(line, sizeof line, "%.3f %.4f %.4f %.4f %.6f %.6f %.6f %.6f\n", s.t, s.truth.x(), s.truth.y(),
                    s.truth.z(), qx, qy, qz, qw);
      f << line;
    }
  }
  {
    std::ofstream f(dir + "/events.csv");
    f << "t,kind,phase,waypoint,x,y,z,roll,pitch,yaw,err_x,err_y,err_z,failsafe,reasons\n";
    char line[512];
    char reasons[160];
    for (const auto& e : r.events) {
      const std::string_view rs = control::describe_reasons(e.reasons, reasons, sizeof reasons);
      std::snprintf(line, sizeof line, "%.3f,%s,%s,%d,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%s,%s\n",
                    hal::to_seconds(e.t - r.start_ns), std::string(control::to_string(e.kind)).c_str(),
                    std::string(control::to_string(e.phase)).c_str(), e.waypoint, e.position.x(), e.position.y(),
                    e.position.z(), e.roll, e.pitch, e.yaw, e.error.x(), e.error.y(), e.error.z(),
                    std::string(control::to_string(e.action)).c_str(), std::string(rs).c_str());
      f << line;
    }
  }
  firmware::sim::PlotInput plot = firmware::sim::plot_input(r, cfg);
  plot.title = title;
  if (!firmware::sim::write_flight_plot(dir + "/plot.png", mission, plot)) {
    std::cerr << "fly_sim: could not write " << dir << "/plot.png\n";
    return false;
  }
  return true;
}

}  // namespace

namespace {

// The flight's outcome, its value the exit status (the same codes as scripts/fly's).
enum class Outcome : int { completed = 0, failsafe_landing = 3, crashed = 4 };

const char* outcome_text(Outcome o) {
  switch (o) {
    case Outcome::completed: return "mission completed, landed and disarmed, no contact";
    case Outcome::failsafe_landing: return "failsafe landing: landed and disarmed, the mission not completed";
    case Outcome::crashed: return "wall, ceiling or hard floor contact, or not landed and disarmed";
  }
  return "?";
}

Outcome classify(const control::Mission& mission, const firmware::sim::FlightResult& r) {
  // The vehicle records every wall or ceiling contact and a floor contact only when it is hard.
  if (r.collisions > 0 || r.wall_collisions > 0 || !r.landed || !r.reached_end) return Outcome::crashed;
  bool all_held = r.waypoint_error_max.size() == mission.waypoints.size();
  for (const double e : r.waypoint_error_max) all_held = all_held && e >= 0.0;
  const bool no_failsafe = r.latched == control::FailsafeAction::none || r.latched == control::FailsafeAction::warn;
  return all_held && no_failsafe ? Outcome::completed : Outcome::failsafe_landing;
}

}  // namespace

static int run_program(int argc, char** argv) {
  std::string mission_path, out = "fly-sim-out";
  bool wind = false;
  std::uint64_t seed = 1;
  std::string estimator_name = "fusion";
  std::vector<firmware::sim::Fault> faults;
  std::vector<std::string> fault_specs;  // as given, for the warning about one that never fired
  hal::kit::CommandLine cl("fly_sim", "Flies a mission file in simulation and writes what happened.");
  cl.positional("MISSION", mission_path, "the mission (.plan or .json)")
      .choice("--estimator", estimator_name, {"fusion", "truth", "truth_plus_noise"},
              "fusion: the estimation loop on the simulated sensors (IMU, baro, laser, tracker);\n"
              "truth (truth_plus_noise): simulated truth plus noise")
      .flag("--wind", wind, "mean wind 1.0 m/s plus 0.5 m/s turbulence and two 2.5 m/s gusts")
      .count("--seed", seed, 0, hal::kit::CommandLine::kNoLimit, "N", "the simulation's seed")
      .output_dir("--out", out, "DIR",
                  "flight.csv (20 Hz: truth, estimate, reference, attitude, commands, battery, phase,\n"
                  "flags, sources), truth.tum, events.csv, plot.png")
      .repeated("--fault", "KIND@T[=VALUE]",
                "position-lost, position-degraded=SIGMA, height-lost, autopilot-link-lost,\n"
                "base-link-lost, battery-drain=CHARGE, pilot-takeover=SECONDS (the serial switch off,\n"
                "then the operator resumes), laser-unplugged, tracker-lost (fusion);\n"
                "T seconds after the start",
                [&faults, &fault_specs](std::string_view v) -> std::string {
                  firmware::sim::Fault f;
                  if (!parse_fault(std::string(v), f)) return "needs KIND@T[=VALUE] with a known KIND and T >= 0";
                  faults.push_back(f);
                  fault_specs.emplace_back(v);
                  return {};
                })
      .epilog("Exit status:\n"
              "   0  the mission completed (every waypoint held, no failsafe), landed and disarmed, no contact\n"
              "   1  the outputs could not be written\n"
              "   2  the arguments or the mission were refused before take-off\n"
              "   3  failsafe landing: landed and disarmed, but the mission was not completed\n"
              "   4  wall, ceiling or hard floor contact, or the vehicle did not land and disarm\n"
              "  70  internal error");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  const auto estimator =
      estimator_name == "fusion" ? firmware::sim::Estimator::fusion : firmware::sim::Estimator::truth_plus_noise;
  const hal::kit::Result<control::Mission> parsed =
      control::load_mission_file(mission_path, firmware::reference_of(firmware::builtin_vehicle()));
  if (!parsed) {
    std::cerr << "fly_sim: " << mission_path << ": " << parsed.error().c_str() << "\n";
    return 2;
  }
  firmware::sim::SimFlightConfig cfg = firmware::sim::default_config();
  cfg.seed = seed;
  cfg.estimator = estimator;
  for (const auto& f : faults) {
    const bool sensor = f.kind == firmware::sim::Fault::Kind::laser_unplugged || f.kind == firmware::sim::Fault::Kind::tracker_lost;
    if (sensor && estimator != firmware::sim::Estimator::fusion) {
      return cl.fail("--fault", "sensor faults (laser-unplugged, tracker-lost) need --estimator fusion");
    }
  }
  cfg.faults = faults;
  if (wind) {
    auto& d = cfg.vehicle.disturbance;
    d.mean_wind = Eigen::Vector3d(1.0, 0.0, 0.0);
    d.turbulence_sigma = 0.5;
    d.gusts[0] = {20.0, 4.0, Eigen::Vector3d(0.0, 2.5, 0.0)};
    d.gusts[1] = {45.0, 3.0, Eigen::Vector3d(-2.5, 0.0, 0.0)};
    d.gust_count = 2;
  }
  const firmware::sim::FlightResult r = firmware::sim::fly(parsed.value(), cfg);
  if (!r.start.ok()) {
    std::cerr << "fly_sim: refused before take-off: " << r.start.error().c_str() << "\n";
    return 2;
  }
  // The plot's title: mission, seed, the options in the order given, the commit
  // ($MAV_GIT_REVISION if set, as scripts/fly passes it, else the build's).
  std::string options;
  for (const hal::kit::CommandLine::Given& g : cl.given_in_order()) {
    if (g.name == "--out") continue;
    options += (options.empty() ? "" : " ") + g.name + (g.value.empty() ? "" : " " + g.value);
  }
  const char* rev = std::getenv("MAV_GIT_REVISION");
  const std::string title = "fly_sim " + std::filesystem::path(mission_path).stem().string() + "  seed " +
                            std::to_string(seed) + "  estimator " + firmware::sim::to_string(r.estimator) +
                            "  options " + (options.empty() ? std::string("(none)") : "'" + options + "'") +
                            "  git " + (rev != nullptr && rev[0] != '\0' ? rev : firmware::kGitRevision);
  if (!write_outputs(out, parsed.value(), r, cfg, title)) return 1;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    if (faults[i].at_s > r.duration_s) {
      std::fprintf(stderr, "fly_sim: warning: --fault %s never fired: the flight ended at %.1f s\n",
                   fault_specs[i].c_str(), r.duration_s);
    }
  }
  char reasons[160];
  std::printf("flight: %.1f s simulated in %llu control cycles, final phase %s, %s, wall hits %d, floor impact %.2f m/s\n",
              r.duration_s, static_cast<unsigned long long>(r.control_cycles),
              std::string(control::to_string(r.final_phase)).c_str(), r.landed ? "landed" : "NOT landed",
              r.wall_collisions, r.max_floor_impact);
  std::printf("tracking error (truth - reference, between and at waypoints): rms %.3f m, max %.3f m\n",
              r.tracking_rms, r.tracking_max);
  std::printf("estimator: %s; estimate - truth in the air while claimed valid: x-y rms %.3f m, max %.3f m; "
              "z rms %.3f m, max %.3f m; of %.1f s airborne, position invalid %.1f s, height invalid %.1f s\n",
              firmware::sim::to_string(r.estimator), r.estimate_error_xy_rms, r.estimate_error_xy_max,
              r.estimate_error_z_rms, r.estimate_error_z_max, r.airborne_s, r.position_invalid_s, r.height_invalid_s);
  if (r.estimator == firmware::sim::Estimator::fusion) {
    for (int i = 0; i < estimation::fusion::kSourceCount; ++i) {
      const auto& st = r.sources[static_cast<std::size_t>(i)];
      if (!st.enabled) continue;
      std::printf("  source %-13s in use %5.1f %% of the flight; at the end %s, used %llu of %llu, rejected %llu, dropouts %llu\n",
                  estimation::fusion::to_string(static_cast<estimation::fusion::Source>(i)),
                  100.0 * r.source_active_fraction[static_cast<std::size_t>(i)], estimation::fusion::to_string(st.reason),
                  static_cast<unsigned long long>(st.used), static_cast<unsigned long long>(st.samples),
                  static_cast<unsigned long long>(st.rejected), static_cast<unsigned long long>(st.dropouts));
    }
    std::printf("  laser: %.0f %% of the horizontal beams returned, %llu of %llu scans nearly empty (walls beyond 5.6 m); "
                "estimator resets %u, late inputs %llu\n",
                100.0 * r.sensor_stats.horizontal_return_fraction,
                static_cast<unsigned long long>(r.sensor_stats.scans_nearly_empty),
                static_cast<unsigned long long>(r.sensor_stats.scans), r.estimator_resets,
                static_cast<unsigned long long>(r.late_inputs));
  }
  std::string unreached;
  for (std::size_t i = 0; i < r.waypoint_error_max.size(); ++i) {
    if (r.waypoint_error_max[i] < 0.0) {
      std::printf("waypoint %zu: not reached\n", i);
      unreached += (unreached.empty() ? "" : " ") + std::to_string(i);
    } else {
      std::printf("waypoint %zu: worst distance while holding %.3f m\n", i, r.waypoint_error_max[i]);
    }
  }
  if (!unreached.empty()) {
    std::printf("unreached waypoints: %s (of %zu)\n", unreached.c_str(), r.waypoint_error_max.size());
  }
  std::printf("captures requested: %u; failsafe: %s (%s)\n", r.captures,
              std::string(control::to_string(r.latched)).c_str(),
              std::string(control::describe_reasons(r.latched_reasons, reasons, sizeof reasons)).c_str());
  for (const control::MissionEvent& e : r.events) {
    if (e.kind != control::EventKind::failsafe) continue;
    std::printf("failsafe first acted at %.1f s: %s (%s)\n", hal::to_seconds(e.t - r.start_ns),
                std::string(control::to_string(e.action)).c_str(),
                std::string(control::describe_reasons(e.reasons, reasons, sizeof reasons)).c_str());
    break;
  }
  const Outcome outcome = classify(parsed.value(), r);
  std::printf("outcome: %s (exit %d)\n", outcome_text(outcome), static_cast<int>(outcome));
  std::printf("wrote %s/{flight.csv,truth.tum,events.csv,plot.png}\n", out.c_str());
  return static_cast<int>(outcome);
}

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("fly_sim", [&] { return run_program(argc, argv); });
}
