#include "firmware/tools/vo_replay_run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "firmware/vehicle_description.hpp"
#include "hal/replay/interpolation.hpp"

namespace firmware::tools {

namespace ev = estimation::evaluation;
namespace vo = estimation::vo;
using hal::replay::ReadError;

const char* to_string(AttitudeMode m) { return m == AttitudeMode::groundtruth ? "groundtruth" : "onboard"; }

hal::replay::CameraCalibration camera_of(const hal::replay::CameraCalibration& c) {
  return firmware::replay_camera(c, firmware::builtin_vehicle());
}

namespace {

// Gyro rotation R_{B(k-1)}^{B(k)} from the IMU samples between two frame
// times: body rates held piecewise constant over each sample interval.
std::optional<Eigen::Quaterniond> gyro_delta(const std::vector<hal::replay::ImuSample>& imu, hal::TimeNs t0,
                                             hal::TimeNs t1) {
  if (imu.size() < 2 || t0 < imu.front().t || t1 > imu.back().t) return std::nullopt;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  auto it = std::upper_bound(imu.begin(), imu.end(), t0, [](hal::TimeNs v, const auto& s) { return v < s.t; });
  hal::TimeNs t = t0;
  // `it` is the first sample after t0; the rate over [t, it->t] is the previous sample's.
  while (t < t1) {
    const auto& rate_sample = *(it - 1);
    const hal::TimeNs next = it == imu.end() ? t1 : std::min(it->t, t1);
    const double dt = hal::to_seconds(next - t);
    const Eigen::Vector3d w = rate_sample.gyro * dt;
    if (w.norm() > 1e-15) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()));
    t = next;
    if (it != imu.end()) ++it;
  }
  return q.normalized();
}

}  // namespace

hal::kit::Result<ReplayReport> run_replay(const hal::replay::Dataset& d, const ReplayOptions& o,
                                             const FrameLoader& load, const Progress& progress) {
  if (d.frames.empty()) return ReadError{d.root, 0, "dataset has no camera frames (cam0/data.csv and its images); a trajectory "
                                      "alone (an sFly folder's vicon and imu files) is rendered into a set with "
                                      "images by scripts/render-datasets"};
  if (o.mode == AttitudeMode::groundtruth && d.groundtruth.empty()) {
    return ReadError{d.root, 0, "--attitude groundtruth needs state_groundtruth_estimate0"};
  }
  const hal::replay::CameraCalibration cam = camera_of(d.camera);
  vo::GroundPlaneOdometer odo(cam, cam.T_BS, o.config);
  ReplayReport r;
  r.has_truth = !d.groundtruth.empty();
  const std::size_t n = o.max_frames > 0 ? std::min(o.max_frames, d.frames.size()) : d.frames.size();
  std::vector<double> wall_ms;
  std::map<std::string, std::vector<double>> stage_ms;
  bool started = false;
  hal::TimeNs prev_t = 0;

  for (std::size_t k = 0; k < n; ++k) {
    const hal::TimeNs t = d.frames[k].t;
    const auto truth = r.has_truth ? hal::replay::pose_at(d.groundtruth, t) : std::nullopt;
    vo::FrameInput in;
    in.t = t;
    const auto h = hal::replay::height_at(d.height, t);
    if (!h) continue;  // outside the height stream: nothing to feed
    in.height = *h;
    if (o.mode == AttitudeMode::groundtruth) {
      if (!truth) continue;
      const Eigen::Vector3d rpy = hal::replay::rpy_from_quaternion(truth->q);
      in.roll = rpy[0];
      in.pitch = rpy[1];
      in.yaw = rpy[2];
    } else {
      const auto a = hal::replay::attitude_at(d.attitude, t);
      if (!a) continue;
      in.roll = a->roll;
      in.pitch = a->pitch;
    }
    if (o.feed_gyro && !d.imu.empty()) {
      if (const auto b = hal::replay::bracket(d.imu, t)) {
        const auto& s0 = d.imu[b->i];
        const auto& s1 = b->i + 1 < d.imu.size() ? d.imu[b->i + 1] : s0;
        in.gyro_rate = s0.gyro + b->s * (s1.gyro - s0.gyro);
      }
      if (started) in.gyro_delta = gyro_delta(d.imu, prev_t, t);
    }
    cv::Mat image = load(k);
    if (image.empty()) return ReadError{d.frames[k].path, 0, "cannot read image (frame " + std::to_string(k) + ")"};
    // A frame of another size than the calibration's is not this camera's: named, not counted as bad input.
    if (d.camera.width > 0 && d.camera.height > 0 && (image.cols != d.camera.width || image.rows != d.camera.height)) {
      return ReadError{d.frames[k].path, 0,
                       "frame " + std::to_string(k) + " is " + std::to_string(image.cols) + " x " +
                           std::to_string(image.rows) + ", the camera's calibration (cam0/sensor.yaml) " +
                           std::to_string(d.camera.width) + " x " + std::to_string(d.camera.height)};
    }
    in.image = image;
    if (!started) {
      // Start at the ground truth's first pose (the paper's convention).
      vo::Pose2 p0;
      if (truth) {
        p0 = {truth->p.x(), truth->p.y(), ev::yaw_of(truth->q)};
      }
      odo.reset(p0);
      started = true;
    }
    const auto c0 = std::chrono::steady_clock::now();
    const vo::OdometerOutput out = odo.process(in);
    const auto c1 = std::chrono::steady_clock::now();
    prev_t = t;
    wall_ms.push_back(std::chrono::duration<double, std::milli>(c1 - c0).count());
    const auto& tm = out.timings_ns;
    const std::pair<const char*, std::int64_t> stages[] = {{"detect", tm.detect},     {"track", tm.track},
                                                           {"undistort", tm.undistort}, {"outliers", tm.outliers},
                                                           {"solve", tm.solve},       {"filter", tm.filter},
                                                           {"total", tm.total}};
    for (const auto& [name, ns] : stages) stage_ms[name].push_back(static_cast<double>(ns) * 1e-6);
    ++r.frames;
    if (out.valid) {
      ++r.valid;
    } else {
      ++r.reasons[vo::to_string(out.reason)];
    }
    const double yaw = out.yaw;
    r.estimate.push_back(ev::pose_from_xyz_rpy(t, out.x, out.y, out.z, in.roll, in.pitch, yaw));
    if (truth) r.truth.push_back({truth->t, truth->p, truth->q});
    r.outputs.push_back(out);
    if (progress) progress(k + 1, n);
  }
  if (r.frames == 0) return ReadError{d.root, 0, "no frame had attitude and height to feed"};
  std::vector<bool> valid(r.outputs.size());
  for (std::size_t i = 0; i < r.outputs.size(); ++i) valid[i] = r.outputs[i].valid;
  r.invalid = ev::valid_time(r.estimate, valid);
  if (r.has_truth && r.truth.size() == r.estimate.size()) {
    // Scored over the frames the odometer marked valid; the path is the whole truth's.
    r.path_length_m = ev::path_length_xy(r.truth);
    const ev::ValidPairs v = ev::valid_pairs(r.estimate, r.truth, valid);
    if (!v.estimate.empty()) {
      r.paper = ev::paper_errors(v.estimate, v.truth);
      r.ate_none_m = ev::ate_rmse(v.estimate, v.truth, ev::Alignment::none);
      r.ate_se2_m = ev::ate_rmse(v.estimate, v.truth, ev::Alignment::se2);
      r.ate_se3_m = ev::ate_rmse(v.estimate, v.truth, ev::Alignment::se3);
      r.drift_percent = ev::drift_percent(v.estimate, v.truth);
    }
  } else {
    r.has_truth = false;
  }
  const auto wall = ev::percentiles(wall_ms);
  r.ms_per_frame = wall.mean;
  r.fps = wall.mean > 0 ? 1000.0 / wall.mean : 0.0;
  for (const char* s : {"detect", "track", "undistort", "outliers", "solve", "filter", "total"}) {
    r.stages.push_back({s, ev::percentiles(stage_ms[s])});
  }
  r.stages.push_back({"process (wall)", wall});
  return r;
}

std::optional<PaperRow> paper_row(const std::string& s, AttitudeMode m) {
  const bool gt = m == AttitudeMode::groundtruth;
  if (s == "DS1") return gt ? PaperRow{641, 6.17, 8.43, 0.66, 11.61, 86.15} : PaperRow{641, 12.10, 5.91, 2.75, 10.82, 92.38};
  if (s == "DS2") return gt ? PaperRow{1681, 8.56, 8.61, 0.56, 10.99, 90.98} : PaperRow{1681, 11.32, 19.22, 7.11, 10.12, 98.78};
  if (s == "DS3") return gt ? PaperRow{2401, 15.37, 7.58, 0.57, 10.77, 92.82} : PaperRow{2401, 11.65, 30.09, 10.39, 9.98, 100.21};
  if (s == "DS4") return gt ? PaperRow{2041, 6.50, 4.41, 0.25, 12.16, 82.21} : PaperRow{2041, 6.91, 7.84, 3.94, 9.30, 107.56};
  return std::nullopt;
}

nlohmann::json to_json(const ReplayReport& r, const ReplayOptions& o, const std::string& path) {
  nlohmann::json j;
  j["dataset"] = path;
  j["attitude"] = to_string(o.mode);
  j["outlier_model"] = o.config.outlier_model == vo::OutlierModel::homography ? "homography" : "ground_motion_2pt";
  j["solver"] = o.config.solver == vo::MotionSolver::linear_lm ? "linear_lm" : "closed_form_rigid";
  j["feed_gyro"] = o.feed_gyro;
  j["frames"] = r.frames;
  j["valid"] = r.valid;
  j["no_measurement"] = r.reasons;
  if (r.has_truth) {
    j["mean_abs_error"] = {{"x_cm", r.paper.x_cm}, {"y_cm", r.paper.y_cm}, {"yaw_deg", r.paper.yaw_deg}};
    j["ate_rmse_m"] = {{"none_xy", r.ate_none_m}, {"se2_xy", r.ate_se2_m}, {"se3_xyz", r.ate_se3_m}};
    j["drift_percent_of_path"] = r.drift_percent;
    j["path_length_xy_m"] = r.path_length_m;
    j["scored"] = "the frames the odometer marked valid";
  }
  j["invalid_time"] = {{"invalid_s", r.invalid.invalid_s},
                       {"total_s", r.invalid.total_s},
                       {"invalid_percent", r.invalid.invalid_percent()},
                       {"longest_s", r.invalid.longest_invalid_s},
                       {"longest_from_s", r.invalid.longest_invalid_from_s}};
  j["ms_per_frame"] = r.ms_per_frame;
  j["fps"] = r.fps;
  for (const auto& s : r.stages) {
    j["stage_ms"][s.stage] = {{"mean", s.ms.mean}, {"p50", s.ms.p50}, {"p90", s.ms.p90}, {"p99", s.ms.p99}, {"max", s.ms.max}};
  }
  return j;
}

std::string table(const ReplayReport& r, const std::string& seq, AttitudeMode mode, bool header) {
  std::string s;
  char line[256];
  if (header) {
    s += "                          frames  ex[cm]  ey[cm]  eyaw[deg]     ms      fps | ATE[cm] raw  SE2   drift[%]\n";
  }
  const char* m = mode == AttitudeMode::groundtruth ? "truth  " : "onboard";
  if (const auto p = paper_row(seq, mode)) {
    std::snprintf(line, sizeof line, "paper %-4s %s        %6d  %6.2f  %6.2f  %9.2f  %6.2f  %7.2f |\n", seq.c_str(), m,
                  p->frames, p->x_cm, p->y_cm, p->yaw_deg, p->ms, p->fps);
    s += line;
  }
  if (r.has_truth) {
    std::snprintf(line, sizeof line, "ours  %-4s %s        %6zu  %6.2f  %6.2f  %9.2f  %6.3f  %7.1f | %7.2f %6.2f %8.2f\n",
                  seq.c_str(), m, r.frames, r.paper.x_cm, r.paper.y_cm, r.paper.yaw_deg, r.ms_per_frame, r.fps,
                  r.ate_none_m * 100, r.ate_se2_m * 100, r.drift_percent);
  } else {
    std::snprintf(line, sizeof line, "ours  %-4s %s        %6zu  (no ground truth)            %6.3f  %7.1f |\n",
                  seq.c_str(), m, r.frames, r.ms_per_frame, r.fps);
  }
  s += line;
  return s;
}

}  // namespace firmware::tools
