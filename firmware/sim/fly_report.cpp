#include "firmware/sim/fly_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>

#include "hal/kit/appendf.hpp"

namespace firmware::sim {

namespace {

using hal::kit::appendf;

std::string str(std::string_view v) { return std::string(v); }


}  // namespace

const char* to_string(FlyOutcome o) {
  switch (o) {
    case FlyOutcome::completed: return "completed";
    case FlyOutcome::failsafe_landing: return "failsafe landing";
    case FlyOutcome::crashed: return "crashed";
    case FlyOutcome::did_not_land: return "did not land";
    case FlyOutcome::refused: return "refused";
  }
  return "?";
}

int exit_code(FlyOutcome o) {
  switch (o) {
    case FlyOutcome::completed: return 0;
    case FlyOutcome::failsafe_landing: return 3;
    case FlyOutcome::crashed:
    case FlyOutcome::did_not_land: return 4;
    case FlyOutcome::refused: return 2;
  }
  return 70;
}

const char* exit_meaning(int code) {
  switch (code) {
    case 0: return "mission completed, landed and disarmed, no wall contact";
    case 2: return "invalid mission or arguments: refused before arming";
    case 3: return "failsafe landing: landed and disarmed, but the mission was not completed";
    case 4: return "wall, ceiling or hard floor contact, or the vehicle did not land and disarm";
    case 70: return "internal error";
  }
  return "?";
}

FlyOutcome classify(const control::Mission& mission, const HilResult& r) {
  if (!r.start_error.empty()) return FlyOutcome::refused;
  const bool contact = r.wall_collisions > 0 || r.floor_collisions > 0;
  if (contact) return FlyOutcome::crashed;
  if (!r.landed || !r.reached_end) return FlyOutcome::did_not_land;
  const bool all_waypoints = r.waypoints_reached >= static_cast<int>(mission.waypoints.size());
  const bool no_failsafe = r.latched == control::FailsafeAction::none || r.latched == control::FailsafeAction::warn;
  return all_waypoints && no_failsafe ? FlyOutcome::completed : FlyOutcome::failsafe_landing;
}

double landing_distance(const control::Mission& mission, const HilResult& r) {
  if (r.samples.empty()) return 0;
  Eigen::Vector2d target = r.samples.front().truth.head<2>();
  if (!mission.waypoints.empty()) target = Eigen::Vector2d(mission.waypoints.back().x, mission.waypoints.back().y);
  return (r.samples.back().truth.head<2>() - target).norm();
}

std::string flight_csv(const HilResult& r) {
  std::string out;
  out.reserve(r.samples.size() * 260 + 512);
  out += "t,x,y,z,yaw,est_x,est_y,est_z,est_yaw,ref_x,ref_y,ref_z,ref_yaw,phase,waypoint,position_valid,"
         "height_valid,position_sigma,on_ground,battery_v,battery_charge";
  for (int i = 0; i < estimation::fusion::kSourceCount; ++i) {
    appendf(out, ",%s", estimation::fusion::to_string(static_cast<estimation::fusion::Source>(i)));
  }
  out += '\n';
  for (const HilSample& s : r.samples) {
    appendf(out, "%.1f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%d,%d,%d,%.4f,%d,%.3f,%.4f", s.t,
            s.truth.x(), s.truth.y(), s.truth.z(), s.truth_yaw, s.estimate.x(), s.estimate.y(), s.estimate.z(),
            s.estimate_yaw, s.reference.x(), s.reference.y(), s.reference.z(), s.reference_yaw,
            str(control::to_string(s.phase)).c_str(), s.waypoint, s.position_valid ? 1 : 0, s.height_valid ? 1 : 0,
            s.position_sigma, s.on_ground ? 1 : 0, s.battery_voltage, s.battery_charge);
    // Each source: "in", "off" (disabled) or the reason it is out.
    for (int i = 0; i < estimation::fusion::kSourceCount; ++i) {
      const auto bit = hil_source_bit(static_cast<estimation::fusion::Source>(i));
      const char* v = (s.sources_enabled & bit) == 0 ? "off"
                      : (s.sources_active & bit) != 0
                          ? "in"
                          : estimation::fusion::to_string(s.out_reason[static_cast<std::size_t>(i)]);
      appendf(out, ",%s", v);
    }
    out += '\n';
  }
  return out;
}

std::string events_csv(const HilResult& r) {
  std::string out = "t,kind,phase,waypoint,x,y,z,roll,pitch,yaw,err_x,err_y,err_z,failsafe,reasons\n";
  char reasons[192];
  for (const control::MissionEvent& e : r.events) {
    const std::string rs = str(control::describe_reasons(e.reasons, reasons, sizeof reasons));
    appendf(out, "%.3f,%s,%s,%d,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%s,%s\n", hal::to_seconds(e.t - r.start_ns),
            str(control::to_string(e.kind)).c_str(), str(control::to_string(e.phase)).c_str(), e.waypoint,
            e.position.x(), e.position.y(), e.position.z(), e.roll, e.pitch, e.yaw, e.error.x(), e.error.y(),
            e.error.z(), str(control::to_string(e.action)).c_str(), rs.c_str());
  }
  return out;
}

std::string captures_csv(const HilResult& r) {
  std::string out =
      "t,waypoint,x,y,z,roll,pitch,yaw,err_x,err_y,err_z,truth_x,truth_y,truth_z\n"
      "# x..yaw: the pose the images are tagged with (the estimate); err: that pose minus the waypoint;"
      " truth: where the vehicle was when the request was reported\n";
  for (const HilCapture& c : r.capture_list) {
    appendf(out, "%.3f,%d,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", c.t, c.waypoint,
            c.position.x(), c.position.y(), c.position.z(), c.roll, c.pitch, c.yaw, c.error.x(), c.error.y(),
            c.error.z(), c.truth.x(), c.truth.y(), c.truth.z());
  }
  return out;
}

std::string timing_txt(const HilResult& r) {
  std::string out;
  appendf(out, "# wall time of each lockstep step per run [us] (steady clock around the step)\n");
  appendf(out, "# %.1f s simulated in %.2f s of wall time: %.2fx real time\n",
          hal::to_seconds(r.start_ns) + r.duration_s, r.wall_s, r.realtime_factor);
  appendf(out, "%-20s %10s %10s %10s %10s %10s\n", "step", "runs", "mean", "p50", "p99", "max");
  for (const StepTiming& t : r.timing) {
    appendf(out, "%-20s %10llu %10.1f %10.1f %10.1f %10.1f\n", t.name.c_str(), static_cast<unsigned long long>(t.runs),
            t.mean_us, t.p50_us, t.p99_us, t.max_us);
  }
  return out;
}

std::string summary_txt(const control::Mission& mission, const HilResult& r, const FlyRunInfo& info) {
  const FlyOutcome o = classify(mission, r);
  const int code = exit_code(o);
  std::string out;
  appendf(out, "mission       %s (%s)\n", info.mission_name.c_str(), info.mission_path.c_str());
  appendf(out, "run           seed %llu, options '%s', git %s\n", static_cast<unsigned long long>(info.seed),
          info.options.c_str(), info.git_revision.c_str());
  appendf(out, "outcome       %s (exit %d: %s)\n", to_string(o), code, exit_meaning(code));
  if (o == FlyOutcome::refused) {
    appendf(out, "refused       %s\n", r.start_error.c_str());
    return out;
  }
  appendf(out, "flight        %.1f s after the start request, final phase %s, %s, max height %.2f m\n", r.duration_s,
          str(control::to_string(r.final_phase)).c_str(), r.landed ? "landed" : "NOT landed", r.max_height);
  const int n = static_cast<int>(mission.waypoints.size());
  std::vector<bool> reached(static_cast<std::size_t>(n), false);
  for (const auto& e : r.events) {
    if (e.kind == control::EventKind::waypoint_reached && e.waypoint >= 0 && e.waypoint < n) {
      reached[static_cast<std::size_t>(e.waypoint)] = true;
    }
  }
  std::string got, missed;
  for (int i = 0; i < n; ++i) appendf(reached[static_cast<std::size_t>(i)] ? got : missed, " %d", i);
  appendf(out, "waypoints     %d of %d reached:%s; unreached:%s\n", r.waypoints_reached, n,
          got.empty() ? " none" : got.c_str(), missed.empty() ? " none" : missed.c_str());
  appendf(out, "captures      %u requested (captures.csv)\n", r.captures);
  if (r.catalog) {
    const CaptureLinkCounters& c = r.capture;
    appendf(out,
            "catalog       %llu images stored; %llu requests, %llu tagged, %llu without a frame, %llu "
            "without a pose, %llu dropped (queue full), %llu refused (no space), %llu failed\n",
            static_cast<unsigned long long>(c.worker.stored), static_cast<unsigned long long>(c.requests),
            static_cast<unsigned long long>(c.tagged), static_cast<unsigned long long>(c.no_frame),
            static_cast<unsigned long long>(c.no_pose), static_cast<unsigned long long>(c.worker.dropped_queue_full),
            static_cast<unsigned long long>(c.worker.refused_no_space), static_cast<unsigned long long>(c.worker.failed));
  }
  if (r.first_failsafe == control::FailsafeAction::none) {
    appendf(out, "failsafe      none\n");
  } else {
    char reasons[192];
    appendf(out, "failsafe      first %s at t=%.1f s (%s); latched at the end: %s\n",
            str(control::to_string(r.first_failsafe)).c_str(), r.first_failsafe_t,
            str(control::describe_reasons(r.first_failsafe_reasons, reasons, sizeof reasons)).c_str(),
            str(control::to_string(r.latched)).c_str());
  }
  appendf(out, "estimate      x-y error rms %.3f m over %.1f s airborne with the estimate claimed valid; %.1f s airborne invalid\n",
          r.estimate_error_xy_rms, r.valid_airborne_s, r.invalid_airborne_s);
  appendf(out, "contacts      %d wall/ceiling, %d hard floor (max floor impact %.2f m/s)\n", r.wall_collisions,
          r.floor_collisions, r.max_floor_impact);
  for (const auto& c : r.collisions) {
    appendf(out, "  contact     t=%.1f s %s at %.2f m/s, at (%.2f, %.2f, %.2f)\n", hal::to_seconds(c.t - r.start_ns),
            hal::sim::to_string(c.surface), c.speed, c.position.x(), c.position.y(), c.position.z());
  }
  if (mission.land) {
    appendf(out, "landing       %.2f m from the mission's landing point (x-y)\n", landing_distance(mission, r));
  } else {
    appendf(out, "landing       none planned (the mission holds at its last waypoint)\n");
  }
  appendf(out, "motors        %llu starts, %llu stops confirmed by the ARM7\n",
          static_cast<unsigned long long>(r.commander.starts), static_cast<unsigned long long>(r.commander.stops));
  appendf(out, "camera        %llu frames through the odometer\n", static_cast<unsigned long long>(r.frames_processed));
  appendf(out, "real time     %.2fx (%.1f s simulated in %.2f s wall; timing.txt)\n", r.realtime_factor,
          hal::to_seconds(r.start_ns) + r.duration_s, r.wall_s);
  return out;
}

std::string write_report_files(const std::string& dir, const control::Mission& mission, const HilResult& r,
                               const FlyRunInfo& info) {
  const std::pair<const char*, std::string> files[] = {
      {"flight.csv", flight_csv(r)},     {"events.csv", events_csv(r)}, {"captures.csv", captures_csv(r)},
      {"timing.txt", timing_txt(r)},     {"summary.txt", summary_txt(mission, r, info)},
  };
  for (const auto& [name, text] : files) {
    const std::string path = dir + "/" + name;
    std::ofstream f(path, std::ios::binary);
    f << text;
    f.close();
    if (!f) return path;
  }
  return {};
}

hal::kit::Result<tools::SurveyReport> survey_report(const control::Mission& mission, const HilResult& r,
                                                    const FlyRunInfo& info, const HilConfig& cfg) {
  namespace ef = estimation::fusion;
  namespace cat = payload::catalog;
  auto opened = cat::ImageCatalog::open(cfg.catalog_dir, cat::OpenMode::read_only);
  if (!opened) return opened.error();
  cat::DownCamera camera;
  camera.model = cfg.vehicle.camera.calibration;
  camera.T_BS = cfg.vehicle.camera.calibration.T_BS;
  auto report = tools::survey_from_catalog(**opened, camera);
  if (!report) return report.error();
  tools::SurveyReport& s = *report;
  s.title = "Survey: " + info.mission_name;
  s.subtitle = "hardware-in-the-loop flight of " + info.mission_path + ", seed " + std::to_string(info.seed) +
               (info.options.empty() ? "" : ", options '" + info.options + "'") + ", git " + info.git_revision + "; " +
               to_string(classify(mission, r)) + ", " + std::to_string(r.captures) + " capture(s) requested, " +
               std::to_string(s.captures.size()) + " stored";
  const hal::sim::world::SimWorldConfig wc = world_config_for(cfg);
  s.hold_min = wc.vehicle.hold.min.head<2>();
  s.hold_max = wc.vehicle.hold.max.head<2>();
  s.ceiling = wc.vehicle.hold.max.z();  // the walls' top (the floor is at z = 0)
  s.planned = {Eigen::Vector2d(cfg.start_x, cfg.start_y)};
  for (const control::Waypoint& w : mission.waypoints) s.planned.emplace_back(w.x, w.y);
  s.flown.clear();
  s.flown_label = "flown (the truth, 10 Hz)";
  // The sources over the flight: after the start request, each 10 Hz sample counts 0.1 s.
  s.sources.clear();
  for (int i = 0; i < ef::kSourceCount; ++i) {
    tools::SourceHealth h;
    h.name = ef::to_string(static_cast<ef::Source>(i));
    h.enabled = false;
    bool was_in = false;
    double since = 0;
    std::vector<std::string> reasons;
    const std::uint8_t bit = hil_source_bit(static_cast<ef::Source>(i));
    for (const HilSample& x : r.samples) {
      if (x.t < 0) continue;
      if ((x.sources_enabled & bit) == 0) continue;
      h.enabled = true;
      const bool in = (x.sources_active & bit) != 0;
      (in ? h.in_use_s : h.out_s) += 0.1;
      if (in && !was_in) since = x.t;
      if (!in && was_in) {
        h.in_use.emplace_back(since, x.t);
        ++h.dropouts;
      }
      if (!in) {
        const std::string why = ef::to_string(x.out_reason[static_cast<std::size_t>(i)]);
        if (std::find(reasons.begin(), reasons.end(), why) == reasons.end()) reasons.push_back(why);
      }
      was_in = in;
    }
    if (was_in && !r.samples.empty()) h.in_use.emplace_back(since, r.samples.back().t);
    for (const std::string& why : reasons) h.out_reasons += (h.out_reasons.empty() ? "" : ", ") + why;
    s.sources.push_back(h);
  }
  for (const HilSample& x : r.samples) {
    if (x.t >= 0) s.flown.push_back(x.truth.head<2>());
  }
  s.duration_s = r.samples.empty() ? 0.0 : std::max(0.0, r.samples.back().t);
  return report;
}

hal::kit::Status write_survey_report(const std::string& dir, const control::Mission& mission, const HilResult& r,
                                     const FlyRunInfo& info, const HilConfig& cfg) {
  auto report = survey_report(mission, r, info, cfg);
  if (!report) return report.error();
  return tools::write_survey_report(dir + "/report.html", cfg.catalog_dir, *report);
}

}  // namespace firmware::sim
