// vo_replay: runs the ground-camera odometer over a dataset (EuRoC-style
// folder or sFly text format) and reports the paper's Table 1 figures.
//
//   vo_replay DATASET [options]   (main()'s declarations, --help)
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hal/kit/command_line.hpp"
#include "estimation/evaluation/trajectory.hpp"
#include "firmware/tools/vo_replay_run.hpp"

namespace {

namespace ev = estimation::evaluation;
namespace vo = estimation::vo;
using firmware::tools::AttitudeMode;

// One panel: a polyline per series, axes with ticks, a title.
void draw_panel(cv::Mat& img, cv::Rect box, const std::vector<std::vector<cv::Point2d>>& series,
                const std::vector<cv::Scalar>& colours, const std::string& title, const std::string& xlabel,
                bool equal_aspect) {
  cv::rectangle(img, box, cv::Scalar(180, 180, 180));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (const auto& p : s) {
      x0 = std::min(x0, p.x);
      x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y);
      y1 = std::max(y1, p.y);
    }
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) y1 = y0 + 1;
  const double padx = 0.05 * (x1 - x0), pady = 0.08 * (y1 - y0);
  x0 -= padx;
  x1 += padx;
  y0 -= pady;
  y1 += pady;
  const cv::Rect inner(box.x + 60, box.y + 28, box.width - 75, box.height - 58);
  double sx = inner.width / (x1 - x0), sy = inner.height / (y1 - y0);
  double ox = 0.0, oy = 0.0;  // centring offsets with equal aspect
  if (equal_aspect) {
    sx = sy = std::min(sx, sy);
    ox = 0.5 * (inner.width - (x1 - x0) * sx);
    oy = 0.5 * (inner.height - (y1 - y0) * sy);
  }
  auto map = [&](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(inner.x + ox + (p.x - x0) * sx),
                     static_cast<int>(inner.y + inner.height - oy - (p.y - y0) * sy));
  };
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, title, {box.x + 8, box.y + 20}, font, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, xlabel, {inner.x + inner.width - 40, box.y + box.height - 4}, font, 0.45, cv::Scalar(60, 60, 60), 1,
              cv::LINE_AA);
  for (int i = 0; i <= 4; ++i) {  // ticks
    char buf[32];
    const double xv = x0 + (x1 - x0) * i / 4.0, yv = y0 + (y1 - y0) * i / 4.0;
    const cv::Point px = map({xv, y0}), py = map({x0, yv});
    cv::line(img, {px.x, inner.y}, {px.x, inner.y + inner.height}, cv::Scalar(230, 230, 230));
    cv::line(img, {inner.x, py.y}, {inner.x + inner.width, py.y}, cv::Scalar(230, 230, 230));
    std::snprintf(buf, sizeof buf, "%.2f", xv);
    cv::putText(img, buf, {px.x - 15, inner.y + inner.height + 14}, font, 0.35, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    std::snprintf(buf, sizeof buf, "%.2f", yv);
    cv::putText(img, buf, {box.x + 5, py.y + 4}, font, 0.35, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (std::size_t k = 0; k < series.size(); ++k) {
    std::vector<cv::Point> pts;
    for (const auto& p : series[k]) pts.push_back(map(p));
    if (pts.size() >= 2) cv::polylines(img, pts, false, colours[k], 1, cv::LINE_AA);
  }
}

bool write_plot(const std::string& file, const firmware::tools::ReplayReport& r, const std::string& title) {
  cv::Mat img(900, 1400, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar truth(40, 160, 40), est(40, 40, 220);  // BGR: green truth, red estimate (as the paper)
  std::vector<cv::Point2d> gxy, exy, gx, ex, gy, ey, gyaw, eyaw;
  const double t0 = r.estimate.empty() ? 0.0 : hal::to_seconds(r.estimate.front().t);
  double unwrap_e = 0, unwrap_g = 0, last_e = 0, last_g = 0;
  for (std::size_t i = 0; i < r.estimate.size(); ++i) {
    const auto& e = r.estimate[i];
    const double t = hal::to_seconds(e.t) - t0;
    exy.push_back({e.p.x(), e.p.y()});
    ex.push_back({t, e.p.x()});
    ey.push_back({t, e.p.y()});
    const double ye = ev::yaw_of(e.q);
    if (i > 0) unwrap_e += std::remainder(ye - last_e, 2 * std::numbers::pi);
    else unwrap_e = ye;
    last_e = ye;
    eyaw.push_back({t, unwrap_e * 180 / std::numbers::pi});
    if (r.has_truth) {
      const auto& g = r.truth[i];
      gxy.push_back({g.p.x(), g.p.y()});
      gx.push_back({t, g.p.x()});
      gy.push_back({t, g.p.y()});
      const double yg = ev::yaw_of(g.q);
      if (i > 0) unwrap_g += std::remainder(yg - last_g, 2 * std::numbers::pi);
      else unwrap_g = yg;
      last_g = yg;
      gyaw.push_back({t, unwrap_g * 180 / std::numbers::pi});
    }
  }
  const std::vector<cv::Scalar> c = {truth, est};
  draw_panel(img, {10, 10, 680, 880}, {gxy, exy}, c, title + "   x-y [m]  (green truth, red estimate)", "x [m]", true);
  draw_panel(img, {700, 10, 690, 290}, {gx, ex}, c, "x [m]", "t [s]", false);
  draw_panel(img, {700, 305, 690, 290}, {gy, ey}, c, "y [m]", "t [s]", false);
  draw_panel(img, {700, 600, 690, 290}, {gyaw, eyaw}, c, "yaw [deg] (unwrapped)", "t [s]", false);
  return cv::imwrite(file, img);
}

}  // namespace

static int run_program(int argc, char** argv) {
  std::string dataset, out, report, plot, sequence, frames_csv;
  firmware::tools::ReplayOptions o;
  std::string preset = "default", solver, outliers;
  bool quiet = false;
  std::string tilt = "per-frame";
  std::string attitude = o.mode == AttitudeMode::groundtruth ? "groundtruth" : "onboard";
  bool no_tilt = false;
  hal::replay::ReadOptions read;
  hal::kit::CommandLine cl("vo_replay",
                           "Runs the ground-camera odometer over a dataset and reports the paper's Table 1 figures.");
  cl.positional("DATASET", dataset, "EuRoC-style folder (mav0/...) or sFly folder (imu_<seq>.txt ...)")
      .choice("--attitude", attitude, {"onboard", "groundtruth", "truth"},
              "onboard: attitude0 roll/pitch, no yaw; groundtruth (truth): the ground truth's")
      .output_file("--out", out, "FILE.tum", "estimated trajectory, TUM format")
      .output_file("--report", report, "FILE.json", "figures as JSON")
      .output_file("--plot", plot, "FILE.png", "x-y path and x, y, yaw against time, with ground truth")
      .choice("--preset", preset, {"default", "paper_plain"}, "paper_plain: the paper's pipeline, plainly")
      .choice("--solver", solver, {"linear_lm", "closed_form"}, "linear_lm (paper) | closed_form (default: the preset's)")
      .choice("--outliers", outliers, {"homography", "ground2pt"}, "homography (paper) | ground2pt (default: the preset's)")
      .off_switch("--no-gyro", o.feed_gyro, "do not feed imu0's gyro")
      .choice("--tilt", tilt, {"per-frame", "shared", "off"},
              "image-based roll/pitch correction: per-frame (each\n"
              "frame its own) | shared (both frames of a pair alike, as\n"
              "OdometerConfig::shared_tilt()) | off")
      .flag("--no-tilt", no_tilt, "same as --tilt off")
      .count("--frames", o.max_frames, 1, hal::kit::CommandLine::kNoLimit, "N", "only the first N frames (default: all)")
      .hide_default()
      .text("--sequence", sequence, "NAME", "paper row to compare with (default: the folder's name)")
      .output_file("--frames-csv", frames_csv, "FILE", "per-frame outputs and quality figures, with ground truth")
      .off_switch("--no-repair", read.repair_angles,
                  "leave angles no motion can make as recorded (default: bridged,\n"
              "each repair listed with its count and spans)")
      .flag("--quiet", quiet, "no progress bar")
      .epilog("Exit status: 0 done, 1 the dataset could not be read or an output not written,\n"
              "2 bad arguments, 70 an internal error.");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  o.mode = attitude == "onboard" ? AttitudeMode::onboard : AttitudeMode::groundtruth;
  if (no_tilt) tilt = "off";
  if (preset == "paper_plain") o.config = vo::OdometerConfig::paper_plain();
  else if (preset != "default") return cl.fail("--preset", "is default or paper_plain", preset);
  if (solver == "linear_lm") o.config.solver = vo::MotionSolver::linear_lm;
  else if (solver == "closed_form") o.config.solver = vo::MotionSolver::closed_form_rigid;
  else if (!solver.empty()) return cl.fail("--solver", "is linear_lm or closed_form", solver);
  if (outliers == "homography") o.config.outlier_model = vo::OutlierModel::homography;
  else if (outliers == "ground2pt") o.config.outlier_model = vo::OutlierModel::ground_motion_2pt;
  else if (!outliers.empty()) return cl.fail("--outliers", "is homography or ground2pt", outliers);
  if (tilt == "off") o.config.aid.estimate_tilt_correction = false;
  else if (tilt == "shared") {
    const vo::OdometerConfig shared = vo::OdometerConfig::shared_tilt();
    o.config.aid.tilt_per_frame = shared.aid.tilt_per_frame;
    o.config.aid.tilt_step_variance_inflation = shared.aid.tilt_step_variance_inflation;
    o.config.filter.meas_sigma_yaw_rad = shared.filter.meas_sigma_yaw_rad;
  } else if (tilt != "per-frame") {
    return cl.fail("--tilt", "is per-frame, shared or off", tilt);
  }
  if (!o.feed_gyro) o.config.aid.use_gyro_yaw = false;
  if (sequence.empty()) {
    std::filesystem::path p = std::filesystem::path(dataset).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
    sequence = p.filename().string();
  }

  auto loaded = hal::replay::load_dataset(dataset, read);
  if (!loaded) {
    std::fprintf(stderr, "vo_replay: %s\n", loaded.error().message().c_str());
    return 1;
  }
  const auto& d = loaded.value();
  for (const auto& rep : d.repairs) {
    std::fprintf(stderr, "vo_replay: %s %s\n", read.repair_angles ? "repaired" : "not repaired", rep.c_str());
  }
  for (const auto& w : hal::replay::coverage_warnings(d)) std::fprintf(stderr, "vo_replay: warning: %s\n", w.c_str());

  const bool bar = !quiet && isatty(STDOUT_FILENO) != 0;
  auto progress = [&](std::size_t done, std::size_t total) {
    if (!bar || (done % 10 != 0 && done != total)) return;
    const int width = 40;
    const int fill = static_cast<int>(width * done / std::max<std::size_t>(total, 1));
    std::printf("\r[%s%s] %zu/%zu", std::string(static_cast<std::size_t>(fill), '#').c_str(),
                std::string(static_cast<std::size_t>(width - fill), ' ').c_str(), done, total);
    if (done == total) std::printf("\r%*s\r", width + 24, "");
    std::fflush(stdout);
  };
  auto load = [&](std::size_t k) { return cv::imread(d.frames[k].path, cv::IMREAD_GRAYSCALE); };

  auto result = firmware::tools::run_replay(d, o, load, progress);
  if (!result) {
    std::fprintf(stderr, "vo_replay: %s\n", result.error().message().c_str());
    return 1;
  }
  const auto& r = result.value();
  std::printf("%s", firmware::tools::table(r, sequence, o.mode).c_str());
  std::printf("valid %zu of %zu frames", r.valid, r.frames);
  for (const auto& [why, count] : r.reasons) std::printf(", %s %d", why.c_str(), count);
  std::printf("; errors scored over the valid frames only, not scored: %s\n", ev::valid_time_text(r.invalid).c_str());
  if (r.has_truth) {
    std::printf("ATE RMSE: %.2f cm without alignment (xy, start at truth), %.2f cm SE(2)-aligned (xy), %.2f cm "
                "SE(3)-aligned (xyz); end-point drift %.2f %% of %.2f m\n",
                r.ate_none_m * 100, r.ate_se2_m * 100, r.ate_se3_m * 100, r.drift_percent, r.path_length_m);
  }
  std::printf("stage [ms]        mean     p50     p90     p99     max\n");
  for (const auto& s : r.stages) {
    std::printf("  %-14s %7.3f %7.3f %7.3f %7.3f %7.3f\n", s.stage.c_str(), s.ms.mean, s.ms.p50, s.ms.p90, s.ms.p99,
                s.ms.max);
  }
  if (!out.empty()) {
    const std::string err = ev::write_tum(out, r.estimate);
    if (!err.empty()) {
      std::fprintf(stderr, "vo_replay: %s\n", err.c_str());
      return 1;
    }
  }
  if (!report.empty()) {
    auto j = firmware::tools::to_json(r, o, dataset);
    j["sequence"] = sequence;
    j["preset"] = preset;
    if (const auto p = firmware::tools::paper_row(sequence, o.mode)) {
      j["paper"] = {{"frames", p->frames}, {"x_cm", p->x_cm}, {"y_cm", p->y_cm}, {"yaw_deg", p->yaw_deg}, {"ms", p->ms}, {"fps", p->fps}};
    }
    std::ofstream f(report);
    f << j.dump(2) << "\n";
    if (!f) {
      std::fprintf(stderr, "vo_replay: cannot write %s\n", report.c_str());
      return 1;
    }
  }
  if (!frames_csv.empty()) {
    std::FILE* f = std::fopen(frames_csv.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "vo_replay: cannot write %s\n", frames_csv.c_str());
      return 1;
    }
    std::fprintf(f, "t_ns,valid,reason,x,y,yaw,dx,dy,dyaw,detected,tracked,inliers,residual_px,texture,"
                    "noise,texture_snr,tilt_roll,tilt_pitch,tilt_sigma_roll,tilt_sigma_pitch,gyro_scale,total_ms,"
                    "sigma_dxy,sigma_dyaw,gt_x,gt_y,gt_yaw\n");
    for (std::size_t i = 0; i < r.outputs.size(); ++i) {
      const auto& e = r.outputs[i];
      const auto& q = e.quality;
      std::fprintf(f, "%lld,%d,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d,%d,%.4f,%.2f,%.3f,%.2f,%.6f,%.6f,%.6f,%.6f,%.5f,%.4f,%.3g,%.3g",
                   static_cast<long long>(e.t), e.valid ? 1 : 0, vo::to_string(e.reason), e.x, e.y, e.yaw, e.dx, e.dy,
                   e.dyaw, q.detected, q.tracked, q.inliers, q.residual_px, q.texture, q.noise,
                   q.texture_snr, q.tilt_correction_roll,
                   q.tilt_correction_pitch, q.tilt_sigma_roll, q.tilt_sigma_pitch, q.gyro_scale, static_cast<double>(e.timings_ns.total) * 1e-6,
                   std::sqrt(std::max(0.0, e.increment_covariance(0, 0))),
                   std::sqrt(std::max(0.0, e.increment_covariance(2, 2))));
      if (r.has_truth) {
        std::fprintf(f, ",%.6f,%.6f,%.6f\n", r.truth[i].p.x(), r.truth[i].p.y(), ev::yaw_of(r.truth[i].q));
      } else {
        std::fprintf(f, ",,,\n");
      }
    }
    std::fclose(f);
  }
  if (!plot.empty() && !write_plot(plot, r, sequence + " " + firmware::tools::to_string(o.mode))) {
    std::fprintf(stderr, "vo_replay: cannot write %s\n", plot.c_str());
    return 1;
  }
  return 0;
}

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("vo_replay", [&] { return run_program(argc, argv); });
}
