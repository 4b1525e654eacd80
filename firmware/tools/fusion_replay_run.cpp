#include "firmware/tools/fusion_replay_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <thread>

#include "estimation/loop/estimation_loop.hpp"
#include "estimation/loop/laser_odometry_worker.hpp"
#include "estimation/loop/log_writer.hpp"
#include "estimation/loop/vo_input.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/replay/interpolation.hpp"

namespace firmware::tools {

namespace ef = estimation::fusion;
namespace el = estimation::loop;
namespace ev = estimation::evaluation;
using hal::TimeNs;

std::string FusionSources::label() const {
  std::string off;
  auto add = [&](bool on, const char* name) {
    if (on) return;
    if (!off.empty()) off += ", ";
    off += "no ";
    off += name;
  };
  add(ground_camera, "camera");
  add(laser, "laser");
  add(mirror_height, "heights");
  add(baro, "baro");
  add(tracker, "tracker");
  return off.empty() ? "all" : off;
}

void FusionSources::declare_switches(hal::kit::CommandLine& cl) {
  cl.off_switch("--no-camera", ground_camera, "leave the ground camera's odometry out")
      .off_switch("--no-laser", laser, "leave the laser's wall and pillar fixes out")
      .off_switch("--no-heights", mirror_height, "leave the laser mirror's heights out")
      .off_switch("--no-baro", baro, "leave the pressure height out")
      .off_switch("--no-tracker", tracker, "leave the optical tracker's fixes out");
}

std::vector<FusionSources> comparison_set() {
  std::vector<FusionSources> v;
  v.push_back({});
  FusionSources s;
  s.ground_camera = false;
  v.push_back(s);
  s = {};
  s.laser = false;
  v.push_back(s);
  s = {};
  s.mirror_height = false;
  v.push_back(s);
  s = {};
  s.baro = false;
  v.push_back(s);
  s = {};
  s.tracker = false;
  v.push_back(s);
  s.ground_camera = false;  // laser odometry alone for x, y, yaw
  v.push_back(s);
  s.ground_camera = true;
  s.laser = false;  // the camera alone
  v.push_back(s);
  return v;
}

ef::FusionConfig fusion_config_for(const hal::replay::Dataset& d, const FusionSources& sources) {
  ef::FusionConfig c;
  const auto idx = [](ef::Source s) { return static_cast<std::size_t>(s); };
  c.enabled[idx(ef::Source::ground_camera)] = sources.ground_camera && !d.frames.empty();
  c.enabled[idx(ef::Source::laser)] = sources.laser && d.laser.present;
  c.enabled[idx(ef::Source::mirror_height)] = sources.mirror_height && d.laser.present && d.laser.mirror_count > 0;
  c.enabled[idx(ef::Source::baro)] = sources.baro && !d.baro.empty();
  c.enabled[idx(ef::Source::tracker)] = sources.tracker && !d.tracker.empty();
  c.enabled[idx(ef::Source::rangefinder)] = false;
  if (d.laser.present) firmware::apply_laser_calibration(d.laser, c);
  return c;
}

namespace {

enum class Kind : std::uint8_t { attitude, imu, baro, scan, camera, tracker };
struct Event {
  TimeNs arrival;
  Kind kind;
  std::size_t index;
};

}  // namespace

hal::kit::Result<FusionReplayReport> run_fusion_replay(const hal::replay::Dataset& d,
                                                         const std::vector<estimation::vo::OdometerOutput>& vo,
                                                         const FusionReplayOptions& o) {
  const std::string root = d.root;
  if (d.attitude.empty()) return hal::replay::ReadError{root, 0, "the dataset has no attitude0 stream"};
  if (d.groundtruth.empty()) return hal::replay::ReadError{root, 0, "the dataset has no ground truth to score against"};
  const ef::FusionConfig config = o.config ? *o.config : fusion_config_for(d, o.sources);

  // Everything the vehicle would have received, at the time it would have.
  std::vector<Event> events;
  for (std::size_t i = 0; i < d.attitude.size(); ++i) events.push_back({d.attitude[i].t + o.autopilot_latency, Kind::attitude, i});
  for (std::size_t i = 0; i < d.imu.size(); ++i) events.push_back({d.imu[i].t + o.autopilot_latency, Kind::imu, i});
  for (std::size_t i = 0; i < d.baro.size(); ++i) events.push_back({d.baro[i].t + o.baro_latency, Kind::baro, i});
  for (std::size_t i = 0; i < d.scans.size(); ++i) events.push_back({d.scans[i].t + o.scan_latency, Kind::scan, i});
  for (std::size_t i = 0; i < vo.size(); ++i)
    events.push_back({vo[i].t + o.camera_latency + vo[i].timings_ns.total, Kind::camera, i});
  for (std::size_t i = 0; i < d.tracker.size(); ++i) events.push_back({d.tracker[i].arrival, Kind::tracker, i});
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.arrival < b.arrival; });

  // The rings and buffers of the vehicle, and its loop.
  auto attitude = std::make_unique<hal::SpscRing<msg::AttitudeSample>>(512);
  auto imu = std::make_unique<hal::SpscRing<msg::ImuSample>>(1024);
  auto baro = std::make_unique<hal::SpscRing<msg::HeightSample>>(256);
  auto scans = std::make_unique<hal::SpscRing<msg::LaserScan>>(8);
  auto camera = std::make_unique<hal::SpscRing<ef::OdometryInput>>(64);
  auto tracker = std::make_unique<hal::SpscRing<ef::TrackerInput>>(64);
  auto telemetry = std::make_unique<hal::TripleBuffer<ef::FusedEstimate>>(ef::FusedEstimate{});
  std::unique_ptr<el::LogWriter> writer;
  if (!o.log_path.empty()) {
    writer = std::make_unique<el::LogWriter>(o.log_path, 256);
    if (!writer->ok()) return hal::replay::ReadError{o.log_path, 0, writer->error()};
    writer->start();
  }
  // The laser worker, run after each loop cycle (on the vehicle, its own thread).
  auto laser = std::make_unique<hal::SpscRing<ef::OdometryInput>>(16);
  auto mirror = std::make_unique<hal::SpscRing<ef::HeightInput>>(16);
  auto laser_worker = std::make_unique<el::LaserOdometryWorker>(config, *scans, *laser, *mirror);
  el::LoopSources sources{attitude.get(), imu.get(), baro.get(), laser.get(), camera.get(),
                          nullptr,        tracker.get(), mirror.get()};
  el::LoopOutputs outputs{nullptr, telemetry.get(), writer ? &writer->ring() : nullptr};
  outputs.laser_attitude = &laser_worker->attitude_in();
  auto loop = std::make_unique<el::EstimationLoop>(config, sources, outputs);

  const hal::replay::PoseSample& g0 = d.groundtruth.front();
  const TimeNs t0 = std::max(g0.t, d.attitude.front().t);
  const auto start = hal::replay::pose_at(d.groundtruth, t0);
  const Eigen::Vector3d rpy0 = hal::replay::rpy_from_quaternion(start ? start->q : g0.q);
  // The start velocity too (a flight recorded in the air, DS1, starts at
  // 0.7 m/s): from the ground truth over its first 50 ms, as the start
  // pose is the ground truth's.
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();
  if (o.start_velocity_from_truth && start) {
    constexpr TimeNs kSpan = 50'000'000;
    if (const auto later = hal::replay::pose_at(d.groundtruth, t0 + kSpan)) v0 = (later->p - start->p) / (kSpan * 1e-9);
  }
  loop->initialise(t0, start ? start->p : g0.p, rpy0.z(), v0);

  auto scan = std::make_unique<msg::LaserScan>();
  el::GroundCameraInput camera_input;
  std::vector<ef::OdometryInput> camera_inputs;
  camera_inputs.reserve(vo.size());
  for (const auto& out : vo) camera_inputs.push_back(camera_input.convert(out));

  auto deliver = [&](const Event& e) {
    switch (e.kind) {
      case Kind::attitude: {
        const auto& a = d.attitude[e.index];
        attitude->try_push({a.t, a.roll, a.pitch, a.yaw});
        break;
      }
      case Kind::imu: {
        const auto& s = d.imu[e.index];
        msg::ImuSample m;
        m.t_ns = s.t;
        for (int i = 0; i < 3; ++i) {
          m.gyro_rad_s[static_cast<std::size_t>(i)] = s.gyro(i);
          m.acc_m_s2[static_cast<std::size_t>(i)] = s.accel(i);
        }
        imu->try_push(m);
        break;
      }
      case Kind::baro: baro->try_push({d.baro[e.index].t, d.baro[e.index].height, 0.0}); break;
      case Kind::scan: {
        const auto& r = d.scans[e.index];
        const int n = std::min<int>(static_cast<int>(r.ranges.size()), static_cast<int>(msg::kMaxScanSteps));
        scan->count = static_cast<std::uint16_t>(n);
        scan->scan_period_ns = static_cast<TimeNs>(1e9 / d.laser.rate_hz);
        scan->step_period_ns = 100'000'000 / 1024;
        scan->stamp_ns = r.t - scan->step_period_ns * (n / 2);
        for (int i = 0; i < n; ++i) {
          const std::size_t k = static_cast<std::size_t>(i);
          scan->angle_rad[k] = static_cast<float>(d.laser.angle_min + d.laser.angle_increment * i);
          scan->range_m[k] = r.ranges[k];
        }
        scans->try_push(*scan);
        break;
      }
      case Kind::camera: camera->try_push(camera_inputs[e.index]); break;
      case Kind::tracker: {
        const auto& f = d.tracker[e.index];
        tracker->try_push({f.t, f.p, f.sigma});
        break;
      }
    }
  };

  FusionReplayReport rep;
  rep.label = o.sources.label();
  std::vector<double> step_us;
  std::size_t valid = 0, vertical_valid = 0;
  const TimeNs t_end = std::min(d.groundtruth.back().t, events.empty() ? t0 : events.back().arrival);
  std::size_t next = 0;
  std::uint64_t cycle = 0;
  for (TimeNs now = t0 + o.period; now <= t_end; now += o.period) {
    while (next < events.size() && events[next].arrival <= now) deliver(events[next++]);
    const auto w0 = std::chrono::steady_clock::now();
    loop->step({cycle++, now, now});
    const auto w1 = std::chrono::steady_clock::now();
    laser_worker->process_ready();
    // Offline the loop runs far faster than real time: let the writer keep up
    // (on the vehicle a full ring drops a block instead, and counts it).
    while (writer && writer->ring().size_approx() > writer->ring().capacity() / 2)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    step_us.push_back(std::chrono::duration<double, std::micro>(w1 - w0).count());
    const ef::FusedEstimate& e = loop->core().estimate();
    ++rep.steps;
    if (e.position_valid) ++valid;
    if (e.vertical_valid) ++vertical_valid;
    const auto g = hal::replay::pose_at(d.groundtruth, now);
    if (!g) continue;
    rep.estimate.push_back(ev::pose_from_xyz_rpy(now, e.position.x(), e.position.y(), e.position.z(), e.roll, e.pitch, e.yaw));
    rep.truth.push_back({now, g->p, g->q});
    rep.estimate_valid.push_back(e.position_valid);
    if (e.position_valid) rep.max_error_m = std::max(rep.max_error_m, (e.position - g->p).head<2>().norm());
    const ef::FusionFilter& f = loop->core().filter();
    if (f.initialised()) {
      if (const auto gf = hal::replay::pose_at(d.groundtruth, f.time())) {
        const Eigen::Vector3d pf = f.position();
        rep.estimate_filter.push_back(ev::pose_from_xyz_rpy(f.time(), pf.x(), pf.y(), pf.z(), e.roll, e.pitch, f.yaw()));
        rep.truth_filter.push_back({f.time(), gf->p, gf->q});
        rep.estimate_filter_valid.push_back(e.position_valid);
        if (e.position_valid) rep.max_error_filter_m = std::max(rep.max_error_filter_m, (pf - gf->p).head<2>().norm());
      }
    }
  }
  loop->flush_log();
  rep.log_blocks_dropped = loop->counters().log_blocks_dropped;
  if (writer) {
    writer->stop();
    rep.log_bytes = writer->bytes_written();
  }
  const ef::FusedEstimate& last = loop->core().estimate();
  rep.sources = last.sources;
  rep.late_inputs = last.late_inputs;
  rep.overflowed_inputs = last.overflowed_inputs;
  rep.resets = last.reset_count;
  rep.checks = last.checks;
  rep.vertical_valid_fraction = rep.steps ? static_cast<double>(vertical_valid) / static_cast<double>(rep.steps) : 0.0;
  rep.valid_fraction = rep.steps ? static_cast<double>(valid) / static_cast<double>(rep.steps) : 0.0;
  rep.step_us = ev::percentiles(step_us);
  score_valid_time(rep);
  rep.invalid_filter = ev::valid_time(rep.estimate_filter, rep.estimate_filter_valid);
  const ev::ValidPairs vf = ev::valid_pairs(rep.estimate_filter, rep.truth_filter, rep.estimate_filter_valid);
  if (!vf.estimate.empty()) {
    rep.paper_filter = ev::paper_errors(vf.estimate, vf.truth);
    rep.ate_filter_m = ev::ate_rmse(vf.estimate, vf.truth, ev::Alignment::none);
  }
  return rep;
}

void score_valid_time(FusionReplayReport& rep) {
  rep.invalid = ev::valid_time(rep.estimate, rep.estimate_valid);
  if (!rep.truth.empty()) rep.path_length_m = ev::path_length_xy(rep.truth);
  const ev::ValidPairs v = ev::valid_pairs(rep.estimate, rep.truth, rep.estimate_valid);
  if (v.estimate.empty()) return;
  rep.paper = ev::paper_errors(v.estimate, v.truth);
  rep.ate_m = ev::ate_rmse(v.estimate, v.truth, ev::Alignment::none);
  rep.ate_se2_m = ev::ate_rmse(v.estimate, v.truth, ev::Alignment::se2);
  rep.drift_percent = ev::drift_percent(v.estimate, v.truth);
}

FusionReplayReport odometer_report(const hal::replay::Dataset& d, const std::vector<estimation::vo::OdometerOutput>& vo) {
  FusionReplayReport rep;
  rep.label = "camera odometer (own)";
  std::size_t valid = 0;
  for (const auto& out : vo) {
    const auto g = hal::replay::pose_at(d.groundtruth, out.t);
    if (!g) continue;
    const auto a = hal::replay::attitude_at(d.attitude, out.t);
    rep.estimate.push_back(ev::pose_from_xyz_rpy(out.t, out.x, out.y, out.z, a ? a->roll : 0.0, a ? a->pitch : 0.0, out.yaw));
    rep.truth.push_back({out.t, g->p, g->q});
    rep.estimate_valid.push_back(out.valid);
    if (out.valid) rep.max_error_m = std::max(rep.max_error_m, (Eigen::Vector2d(out.x, out.y) - g->p.head<2>()).norm());
    ++rep.steps;
    if (out.valid) ++valid;
  }
  for (auto& s : rep.sources) s.enabled = false;
  rep.valid_fraction = rep.steps ? static_cast<double>(valid) / static_cast<double>(rep.steps) : 0.0;
  score_valid_time(rep);
  return rep;
}

nlohmann::json to_json(const FusionReplayReport& r) {
  nlohmann::json j;
  j["sources"] = r.label;
  j["steps"] = r.steps;
  j["x_cm"] = r.paper.x_cm;
  j["y_cm"] = r.paper.y_cm;
  j["yaw_deg"] = r.paper.yaw_deg;
  j["ate_m"] = r.ate_m;
  j["ate_se2_m"] = r.ate_se2_m;
  j["max_error_m"] = r.max_error_m;
  j["drift_percent"] = r.drift_percent;
  j["path_length_m"] = r.path_length_m;
  j["valid_fraction"] = r.valid_fraction;
  // The figures above are over the time the estimate claimed valid; this is the rest.
  j["scored"] = "the time the estimate claimed valid";
  j["invalid_time"] = {{"invalid_s", r.invalid.invalid_s},
                       {"total_s", r.invalid.total_s},
                       {"invalid_percent", r.invalid.invalid_percent()},
                       {"longest_s", r.invalid.longest_invalid_s},
                       {"longest_from_s", r.invalid.longest_invalid_from_s}};
  j["late_inputs"] = r.late_inputs;
  j["overflowed_inputs"] = r.overflowed_inputs;
  j["resets"] = r.resets;
  j["vertical_valid_fraction"] = r.vertical_valid_fraction;
  j["input_checks"] = {{"imu_refused", r.checks.imu_refused},
                       {"heights_contradicting", r.checks.heights_contradicting},
                       {"floor_steps", r.checks.floor_steps},
                       {"faults", input_faults(r)}};
  j["step_us"] = {{"p50", r.step_us.p50}, {"p90", r.step_us.p90}, {"p99", r.step_us.p99}, {"max", r.step_us.max}};
  nlohmann::json s = nlohmann::json::object();
  for (int i = 0; i < ef::kSourceCount; ++i) {
    const ef::SourceStatus& st = r.sources[static_cast<std::size_t>(i)];
    s[ef::to_string(static_cast<ef::Source>(i))] = {
        {"active", st.active}, {"reason", ef::to_string(st.reason)}, {"samples", st.samples}, {"used", st.used},
        {"invalid", st.invalid}, {"rejected", st.rejected},   {"dropouts", st.dropouts}, {"mean_nis", st.mean_nis}};
  }
  j["source_status"] = s;
  return j;
}

std::string input_faults(const FusionReplayReport& r) {
  std::string out;
  for (ef::InputFault f : {ef::InputFault::accel_sign, ef::InputFault::gyro_attitude, ef::InputFault::height_contradicts}) {
    if ((r.checks.faults_seen & (1u << static_cast<unsigned>(f))) == 0) continue;
    char line[320];
    const unsigned long long n =
        f == ef::InputFault::height_contradicts ? r.checks.heights_contradicting : r.checks.imu_refused;
    std::snprintf(line, sizeof line, "input refused (%s): %s; %llu %s\n", r.label.c_str(), ef::to_string(f), n,
                  f == ef::InputFault::height_contradicts ? "readings" : "IMU samples refused in all");
    out += line;
  }
  return out;
}

std::string fusion_table(const std::vector<FusionReplayReport>& rows) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-24s %7s %7s %8s %8s %8s %7s %6s %6s  %s\n", "sources", "x [cm]", "y [cm]",
                "yaw[deg]", "ATE [m]", "max [m]", "drift%", "valid", "p99us", "used/rejected per source");
  out += line;
  for (const FusionReplayReport& r : rows) {
    std::string used;
    for (int i = 0; i < ef::kSourceCount; ++i) {
      const ef::SourceStatus& st = r.sources[static_cast<std::size_t>(i)];
      if (!st.enabled) continue;
      char b[96];
      std::snprintf(b, sizeof b, "%s%s %llu/%llu nis %.1f", used.empty() ? "" : ", ",
                    ef::to_string(static_cast<ef::Source>(i)), static_cast<unsigned long long>(st.used),
                    static_cast<unsigned long long>(st.rejected), st.mean_nis);
      used += b;
    }
    std::snprintf(line, sizeof line, "%-24s %7.2f %7.2f %8.2f %8.3f %8.3f %7.2f %5.0f%% %6.0f  %s\n", r.label.c_str(),
                  r.paper.x_cm, r.paper.y_cm, r.paper.yaw_deg, r.ate_m, r.max_error_m, r.drift_percent,
                  100.0 * r.valid_fraction, r.step_us.p99, used.c_str());
    out += line;
  }
  // The errors are scored only where the estimate claimed valid: the rest of the time, beside them.
  out += "errors scored over the time each estimate claimed valid; not scored:\n";
  for (const FusionReplayReport& r : rows) {
    std::snprintf(line, sizeof line, "  %-22s %s\n", r.label.c_str(), ev::valid_time_text(r.invalid).c_str());
    out += line;
  }
  return out;
}

}  // namespace firmware::tools

namespace firmware::tools {

PlateMeasure measure_plates(const ev::Trajectory& estimate, const ev::Trajectory& truth,
                            const std::vector<PlateBox>& plates, double margin, TimeNs before, TimeNs after) {
  PlateMeasure m;
  const std::size_t n = std::min(estimate.size(), truth.size());
  if (n == 0) return m;
  std::vector<int> over(n, -1);
  std::vector<double> e(n);
  for (std::size_t i = 0; i < n; ++i) {
    e[i] = estimate[i].p.z() - truth[i].p.z();
    const Eigen::Vector2d xy = truth[i].p.head<2>();
    for (std::size_t k = 0; k < plates.size(); ++k) {
      const PlateBox& b = plates[k];
      if ((xy.array() >= b.lo.array() - margin).all() && (xy.array() <= b.hi.array() + margin).all()) {
        over[i] = static_cast<int>(k);
        break;
      }
    }
  }
  const TimeNs t0 = truth.front().t;
  std::vector<bool> near(n, false);  // over a plate or within `after` of leaving one
  std::size_t i = 0;
  while (i < n) {
    if (over[i] < 0) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && over[j] >= 0) ++j;
    const TimeNs t_in = truth[i].t, t_out = truth[j - 1].t;
    double sum = 0.0;
    int count = 0;
    for (std::size_t k = i; k-- > 0 && truth[k].t >= t_in - before;) {
      sum += e[k];
      ++count;
    }
    const double e_before = count > 0 ? sum / count : e[i];
    PlateCrossing c;
    c.plate = over[i];
    c.t_in = 1e-9 * static_cast<double>(t_in - t0);
    c.t_out = 1e-9 * static_cast<double>(t_out - t0);
    for (std::size_t k = i; k < n && truth[k].t <= t_out + after; ++k) {
      c.move_m = std::max(c.move_m, std::abs(e[k] - e_before));
      near[k] = true;
    }
    m.largest_move_m = std::max(m.largest_move_m, c.move_m);
    m.crossings.push_back(c);
    i = j;
  }
  std::vector<double> off;
  for (std::size_t k = 0; k < n; ++k) {
    if (near[k]) m.max_error_over_m = std::max(m.max_error_over_m, std::abs(e[k]));
    else off.push_back(std::abs(e[k]));
  }
  if (!off.empty()) {
    std::sort(off.begin(), off.end());
    m.off_p50_m = off[off.size() / 2];
    m.off_max_m = off.back();
  }
  return m;
}

hal::kit::Result<std::vector<PlateBox>> read_plates(const std::string& dataset) {
  const std::string path = dataset + "/render.json";
  std::ifstream f(path);
  if (!f) return hal::replay::ReadError{path, 0, "cannot open it (a rendered dataset's description: the plates)"};
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  const nlohmann::json* list = nullptr;
  if (j.is_object() && j.contains("sensor_streams") && j["sensor_streams"].is_object() &&
      j["sensor_streams"].contains("hold") && j["sensor_streams"]["hold"].is_object() &&
      j["sensor_streams"]["hold"].contains("plates_under_path"))
    list = &j["sensor_streams"]["hold"]["plates_under_path"];
  if (list == nullptr || !list->is_array())
    return hal::replay::ReadError{path, 0, "no sensor_streams.hold.plates_under_path list"};
  std::vector<PlateBox> plates;
  for (const auto& p : *list) {
    const bool ok = p.is_object() && p.contains("lo") && p.contains("hi") && p["lo"].is_array() &&
                    p["hi"].is_array() && p["lo"].size() >= 2 && p["hi"].size() >= 2 && p["lo"][0].is_number() &&
                    p["lo"][1].is_number() && p["hi"][0].is_number() && p["hi"][1].is_number();
    if (!ok) return hal::replay::ReadError{path, 0, "a plate without numeric lo and hi corners"};
    plates.push_back({{p["lo"][0].get<double>(), p["lo"][1].get<double>()},
                      {p["hi"][0].get<double>(), p["hi"][1].get<double>()}});
  }
  return plates;
}

std::string plates_text(const PlateMeasure& m) {
  std::string s;
  char line[200];
  for (std::size_t k = 0; k < m.crossings.size(); ++k) {
    const PlateCrossing& c = m.crossings[k];
    std::snprintf(line, sizeof line, "  crossing %zu: plate %d, %.1f-%.1f s, height moved %.1f cm\n", k + 1, c.plate,
                  c.t_in, c.t_out, 100.0 * c.move_m);
    s += line;
  }
  std::snprintf(line, sizeof line,
                "plates: %zu crossings, largest move of the height error %.1f cm, |z error| over them max %.1f cm; "
                "off them p50 %.1f cm, max %.1f cm\n",
                m.crossings.size(), 100.0 * m.largest_move_m, 100.0 * m.max_error_over_m, 100.0 * m.off_p50_m,
                100.0 * m.off_max_m);
  s += line;
  return s;
}

}  // namespace firmware::tools
