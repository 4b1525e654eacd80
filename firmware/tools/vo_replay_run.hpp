#pragma once
// The replay of the ground-camera odometer over a dataset, shared by the
// vo_replay tool and the end-to-end test: per frame it interpolates attitude,
// height and the gyro rotation to the frame time, feeds the odometer, and
// collects the estimate, the ground truth and the timings; then computes the
// paper's Table 1 figures, ATE, drift and per-stage percentiles.
//
// Modes (the paper's Table 1 rows): groundtruth feeds roll, pitch and yaw of
// the ground truth; onboard feeds attitude0's roll and pitch and no yaw. Both
// feed height0 (the paper fed the Vicon height in both modes; in the rendered
// sets height0 is the true height with 5 mm noise) and, when imu0 exists, the
// gyro rotation since the previous frame.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "estimation/evaluation/metrics.hpp"
#include "estimation/evaluation/valid_time.hpp"
#include "estimation/vo/ground_plane_odometer.hpp"
#include "hal/replay/dataset.hpp"

namespace firmware::tools {

enum class AttitudeMode { groundtruth, onboard };
const char* to_string(AttitudeMode m);

struct ReplayOptions {
  AttitudeMode mode = AttitudeMode::onboard;
  estimation::vo::OdometerConfig config = estimation::vo::OdometerConfig::defaults();
  bool feed_gyro = true;
  std::size_t max_frames = 0;  // 0: all
};

struct StageStats {
  std::string stage;
  estimation::evaluation::Percentiles ms;
};

struct ReplayReport {
  std::size_t frames = 0;
  std::size_t valid = 0;
  std::map<std::string, int> reasons;   // no-measurement reasons and their counts
  estimation::evaluation::Trajectory estimate;
  estimation::evaluation::Trajectory truth;  // paired with estimate (same index) when has_truth
  bool has_truth = false;
  // The figures below are over the frames whose output the odometer marked
  // valid only (estimation/evaluation/valid_time.hpp); the time of the others:
  estimation::evaluation::ValidTime invalid;
  estimation::evaluation::PaperErrors paper;
  double ate_none_m = 0.0, ate_se2_m = 0.0, ate_se3_m = 0.0;
  double drift_percent = 0.0;
  double path_length_m = 0.0;
  double ms_per_frame = 0.0;  // mean wall-clock of process(), image in memory
  double fps = 0.0;
  std::vector<StageStats> stages;  // the odometer's own stage timings
  std::vector<estimation::vo::OdometerOutput> outputs;
};

// Returns the 8-bit grey image of frame k, or an empty Mat on failure.
using FrameLoader = std::function<cv::Mat(std::size_t)>;
using Progress = std::function<void(std::size_t done, std::size_t total)>;

// The camera a replay runs with: the dataset's own calibration, or the vehicle
// description's where the dataset has no intrinsics.
hal::replay::CameraCalibration camera_of(const hal::replay::CameraCalibration& c);

hal::kit::Result<ReplayReport> run_replay(const hal::replay::Dataset& dataset, const ReplayOptions& options,
                                             const FrameLoader& load, const Progress& progress = {});

// The reference paper's Table 1 row for DS1..DS4 and a mode, if known.
struct PaperRow {
  int frames = 0;
  double x_cm = 0, y_cm = 0, yaw_deg = 0, ms = 0, fps = 0;
};
std::optional<PaperRow> paper_row(const std::string& sequence, AttitudeMode mode);

nlohmann::json to_json(const ReplayReport& r, const ReplayOptions& o, const std::string& dataset_path);
// Table 1 style lines: header, the paper's row (if known) and ours.
std::string table(const ReplayReport& r, const std::string& sequence, AttitudeMode mode, bool header = true);

}  // namespace firmware::tools
