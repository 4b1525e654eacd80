// fusion_replay DATASET [options]: the estimation loop over a recorded or
// rendered flight, with each source on or off; prints the fused trajectory's
// error against ground truth. See firmware/tools/fusion_replay_run.hpp.
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "estimation/fusion/noise_model_text.hpp"
#include "estimation/loop/estimator_log.hpp"
#include "firmware/tools/fusion_replay_run.hpp"
#include "firmware/tools/vo_replay_run.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/kit/number_text.hpp"

namespace {

// The odometer's outputs as raw records (a cache for one build on one
// machine: the header holds the record's size and count, nothing portable).
constexpr char kCacheMagic[8] = {'M', 'A', 'V', 'V', 'O', 'C', '1', '\n'};

bool read_odometer_cache(const std::string& path, std::size_t frames, std::vector<estimation::vo::OdometerOutput>& vo) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  char magic[8] = {};
  std::uint64_t size = 0, count = 0;
  f.read(magic, sizeof magic);
  f.read(reinterpret_cast<char*>(&size), sizeof size);
  f.read(reinterpret_cast<char*>(&count), sizeof count);
  if (!f || !std::equal(magic, magic + 8, kCacheMagic) || size != sizeof(estimation::vo::OdometerOutput) ||
      count != frames) {
    std::fprintf(stderr, "fusion_replay: %s is not this build's odometer cache for these %zu frames: not used\n",
                 path.c_str(), frames);
    return false;
  }
  vo.resize(count);
  f.read(reinterpret_cast<char*>(vo.data()), static_cast<std::streamsize>(count * size));
  if (!f) {
    std::fprintf(stderr, "fusion_replay: %s is truncated: not used\n", path.c_str());
    vo.clear();
    return false;
  }
  return true;
}

bool write_odometer_cache(const std::string& path, const std::vector<estimation::vo::OdometerOutput>& vo) {
  std::ofstream f(path, std::ios::binary);
  const std::uint64_t size = sizeof(estimation::vo::OdometerOutput), count = vo.size();
  f.write(kCacheMagic, sizeof kCacheMagic);
  f.write(reinterpret_cast<const char*>(&size), sizeof size);
  f.write(reinterpret_cast<const char*>(&count), sizeof count);
  f.write(reinterpret_cast<const char*>(vo.data()), static_cast<std::streamsize>(count * size));
  return static_cast<bool>(f);
}

// "SCALE,PER_METRE,PER_RADIAN[,FLOOR_XY,FLOOR_YAW]" into `target` (the floor
// sigmas -1, kept, when left out).
hal::kit::CommandLine::Handler noise_model(std::optional<estimation::fusion::NoiseModel>& target) {
  return [&target](std::string_view v) -> std::string {
    target = estimation::fusion::parse_noise_model(v);
    return target ? std::string() : std::string(estimation::fusion::kNoiseModelSyntax);
  };
}

}  // namespace

static int run_program(int argc, char** argv) {
  namespace ft = firmware::tools;
  std::string dataset, out, report, log, odometer_cache, odometer_out;
  ft::FusionReplayOptions options;
  bool compare = false, quiet = false, filter_time = false, plates = false;
  bool publish_through_camera = false, publish_on_imu = false;
  hal::replay::ReadOptions read;
  std::size_t max_frames = 0;
  std::optional<estimation::fusion::NoiseModel> camera_noise, laser_noise;
  hal::kit::CommandLine cl("fusion_replay",
                           "The estimation loop over a recorded or rendered flight, with each source on or off;\n"
                           "prints the fused trajectory's error against ground truth.");
  cl.positional("DATASET", dataset, "EuRoC-style folder (docs/datasets.md)");
  options.sources.declare_switches(cl);
  cl.flag("--compare", compare, "run all, each source off, and the odometers alone; one row each")
      .output_file("--out", out, "FILE.tum", "the fused trajectory (one pose per loop cycle)")
      .output_file("--report", report, "FILE.json", "figures and the health of each source")
      .output_file("--log", log, "FILE.elog", "write the estimator log, then replay it and check it bit for bit")
      .count("--max-frames", max_frames, 1, hal::kit::CommandLine::kNoLimit, "N", "only the first N camera frames (default: all)")
      .hide_default()
      .value("--camera-noise", "S,M,R[,FXY,FYAW]",
             "the camera odometer's noise model: covariance scale, sigma per metre\n"
             "moved, per radian turned, and the floor sigmas added (m, rad)\n"
             "(calibration: aim for a mean NIS near 3)",
             noise_model(camera_noise))
      .value("--laser-noise", "S,M,R[,FXY,FYAW]", "the same for the laser odometer", noise_model(laser_noise))
      .text("--odometer-cache", odometer_cache, "FILE",
            "keep the camera odometer's outputs in FILE: read them from it when it\n"
            "exists (same build, same frames), else run the odometer and write it;\n"
            "the rows are then deterministic (the outputs' processing times too)")
      .output_file("--odometer-out", odometer_out, "FILE.tum", "the camera odometer's own trajectory (one pose per frame)")
      .flag("--filter-time", filter_time,
            "also score each run at the filter's own time (the published estimate\n"
            "is that one predicted forward through the lag on the IMU)")
      .flag("--publish-through-camera", publish_through_camera,
            "predict the published estimate through the camera increments already\n"
            "queued as well as the IMU (FusionConfig::publish_through_camera on)")
      .flag("--publish-on-imu", publish_on_imu,
            "predict the published estimate on the IMU alone (that option off)")
      .off_switch("--start-at-rest", options.start_velocity_from_truth,
                  "start the filter with zero velocity (default: the ground truth's\n"
                  "velocity at the start, as its pose)")
      .off_switch("--no-repair", read.repair_angles,
                  "leave angles no motion can make as recorded (default: bridged,\n"
              "each repair listed with its count and spans)")
      .flag("--plates", plates,
            "the fused height over the plates of a rendered dataset (render.json):\n"
            "per crossing, the largest change of the height error from 1 s before\n"
            "until 0.5 s after (the body within 10 cm of the plate's box)")
      .flag("--quiet", quiet, "no progress bar")
      .epilog("The last row is the camera odometer's own output, scored the same way at its frame times.\n"
              "Exit status: 0 done, 1 the dataset could not be read or replayed, 2 bad arguments,\n"
              "70 an internal error.");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  auto loaded = hal::replay::load_dataset(dataset, read);
  if (!loaded) {
    std::fprintf(stderr, "fusion_replay: %s\n", loaded.error().message().c_str());
    return 1;
  }
  const hal::replay::Dataset& d = loaded.value();
  for (const auto& rep : d.repairs) {
    std::fprintf(stderr, "fusion_replay: %s %s\n", read.repair_angles ? "repaired" : "not repaired", rep.c_str());
  }
  // Each run is scored over the ground truth: a stream that stops early leaves the rest to the others.
  for (const auto& w : hal::replay::coverage_warnings(d)) std::fprintf(stderr, "fusion_replay: warning: %s\n", w.c_str());
  std::vector<ft::PlateBox> plate_boxes;
  if (plates) {
    auto p = ft::read_plates(dataset);
    if (!p) {
      std::fprintf(stderr, "fusion_replay: --plates: %s\n", p.error().message().c_str());
      return 1;
    }
    plate_boxes = p.value();
  }
  if (!d.laser.present) std::fprintf(stderr, "fusion_replay: %s has no scan0: the laser and its heights are off\n", dataset.c_str());

  // The ground-camera odometer first (onboard attitude, as on the vehicle).
  ft::ReplayOptions vo_options;
  vo_options.mode = ft::AttitudeMode::onboard;
  vo_options.max_frames = max_frames;
  const bool bar = !quiet && isatty(STDOUT_FILENO) != 0;
  auto progress = [&](std::size_t done, std::size_t total) {
    if (!bar || (done % 10 != 0 && done != total)) return;
    std::printf("\rcamera odometer %zu/%zu", done, total);
    if (done == total) std::printf("\r%40s\r", "");
    std::fflush(stdout);
  };
  auto load = [&](std::size_t k) { return cv::imread(d.frames[k].path, cv::IMREAD_GRAYSCALE); };
  std::vector<estimation::vo::OdometerOutput> vo;
  const std::size_t frames = max_frames > 0 ? std::min(max_frames, d.frames.size()) : d.frames.size();
  if (!odometer_cache.empty() && frames > 0 && read_odometer_cache(odometer_cache, frames, vo)) {
    std::printf("camera odometer: %zu frames from %s\n", vo.size(), odometer_cache.c_str());
  } else if (!d.frames.empty()) {
    auto r = ft::run_replay(d, vo_options, load, progress);
    if (!r) {
      std::fprintf(stderr, "fusion_replay: %s\n", r.error().message().c_str());
      return 1;
    }
    vo = r.value().outputs;
    std::printf("camera odometer: %zu frames, %zu valid, %.2f ms per frame\n", r.value().frames, r.value().valid,
                r.value().ms_per_frame);
    if (!odometer_cache.empty() && vo.size() == frames && !write_odometer_cache(odometer_cache, vo))
      std::fprintf(stderr, "fusion_replay: cannot write %s\n", odometer_cache.c_str());
  }

  std::vector<ft::FusionSources> runs = compare ? ft::comparison_set() : std::vector<ft::FusionSources>{options.sources};
  std::vector<ft::FusionReplayReport> rows;
  estimation::fusion::FusionConfig first_config;
  nlohmann::json json = nlohmann::json::array();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    ft::FusionReplayOptions o = options;
    o.sources = runs[k];
    o.log_path = k == 0 ? log : std::string();
    estimation::fusion::FusionConfig c = ft::fusion_config_for(d, o.sources);
    if (camera_noise) estimation::fusion::apply_camera_noise(c, *camera_noise);
    if (publish_through_camera) c.publish_through_camera = true;
    if (publish_on_imu) c.publish_through_camera = false;
    if (laser_noise) estimation::fusion::apply_laser_noise(c, *laser_noise);
    o.config = c;
    if (k == 0) first_config = c;
    auto r = ft::run_fusion_replay(d, vo, o);
    if (!r) {
      std::fprintf(stderr, "fusion_replay: %s\n", r.error().message().c_str());
      return 1;
    }
    rows.push_back(r.value());
    json.push_back(ft::to_json(r.value()));
    if (k == 0 && !out.empty()) {
      const hal::kit::Status written = estimation::evaluation::write_tum(out, r.value().estimate);
      if (!written) {
        std::fprintf(stderr, "fusion_replay: %s\n", written.error().c_str());
        return 1;
      }
    }
  }
  if (!vo.empty()) {
    const ft::FusionReplayReport own = ft::odometer_report(d, vo);
    if (!odometer_out.empty()) {
      const hal::kit::Status written = estimation::evaluation::write_tum(odometer_out, own.estimate);
      if (!written) {
        std::fprintf(stderr, "fusion_replay: %s\n", written.error().c_str());
        return 1;
      }
    }
    rows.push_back(own);
  }
  std::printf("%s", ft::fusion_table(rows).c_str());
  if (filter_time) {
    std::printf("scored at the filter's time (now minus the lag, nothing predicted forward):\n");
    std::vector<ft::FusionReplayReport> at_filter;
    for (const auto& r : rows) {
      if (r.estimate_filter.empty()) continue;
      ft::FusionReplayReport f = r;
      f.paper = r.paper_filter;
      f.ate_m = r.ate_filter_m;
      f.max_error_m = r.max_error_filter_m;
      f.invalid = r.invalid_filter;
      at_filter.push_back(f);
    }
    std::printf("%s", ft::fusion_table(at_filter).c_str());
  }
  const auto& first = rows.front();
  // Inputs that contradict themselves (the first run's: every run sees the same inputs).
  const std::string faults = ft::input_faults(first);
  if (!faults.empty()) {
    std::printf("%s", faults.c_str());
    std::fprintf(stderr, "fusion_replay: %s", faults.c_str());
  }
  std::printf("floor steps (plates) %llu; vertical channel valid %.0f %% of cycles\n",
              static_cast<unsigned long long>(first.checks.floor_steps), 100.0 * first.vertical_valid_fraction);
  if (plates) {
    std::printf("%s", ft::plates_text(ft::measure_plates(first.estimate, first.truth, plate_boxes)).c_str());
    if (filter_time)
      std::printf("at the filter's time: %s",
                  ft::plates_text(ft::measure_plates(first.estimate_filter, first.truth_filter, plate_boxes)).c_str());
  }
  std::printf("path %.1f m, %zu loop cycles; cycle time p50 %.0f us, p99 %.0f us, max %.0f us; late inputs %llu\n",
              first.path_length_m, first.steps, first.step_us.p50, first.step_us.p99, first.step_us.max,
              static_cast<unsigned long long>(first.late_inputs));

  if (!log.empty()) {
    std::string error;
    const std::vector<std::uint8_t> bytes = estimation::loop::read_log_file(log, error);
    if (bytes.empty()) {
      std::fprintf(stderr, "fusion_replay: %s\n", error.c_str());
      return 1;
    }
    estimation::fusion::FusionCore core(first_config);
    const auto rr = estimation::loop::replay_log(bytes, core);
    if (rows.front().log_blocks_dropped > 0)
      std::printf("estimator log: %llu blocks dropped (the writer fell behind)\n",
                  static_cast<unsigned long long>(rows.front().log_blocks_dropped));
    std::printf("estimator log %s: %zu bytes; its replay reproduced %llu of %llu estimates bit for bit\n", log.c_str(),
                bytes.size(), static_cast<unsigned long long>(rr.estimates_checked - rr.mismatches),
                static_cast<unsigned long long>(rr.estimates_checked));
    if (!rr.reproduced()) return 3;
  }
  if (!report.empty()) {
    std::ofstream f(report);
    f << json.dump(2) << "\n";
    if (!f) {
      std::fprintf(stderr, "fusion_replay: cannot write %s\n", report.c_str());
      return 1;
    }
  }
  return 0;
}

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("fusion_replay", [&] { return run_program(argc, argv); });
}
