#pragma once
// The replay of the whole estimation loop over a dataset: the dataset's
// streams become the drivers' samples, each delivered to the loop's rings
// when it would have arrived on the vehicle (its latency), and the loop
// runs at its fixed rate on a simulated clock, exactly the code that flies
// (estimation::loop::EstimationLoop). The ground-camera odometer runs first
// over the frames (firmware/tools/vo_replay_run.hpp); its outputs arrive
// after their own processing time.
//
// Sources can be switched off one by one, to show what each contributes
// and that the loss of any one is survived.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimation/evaluation/metrics.hpp"
#include "estimation/evaluation/valid_time.hpp"
#include "estimation/fusion/fusion_core.hpp"
#include "estimation/vo/ground_plane_odometer.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/replay/dataset.hpp"

namespace firmware::tools {

struct FusionSources {
  bool ground_camera = true, laser = true, mirror_height = true, baro = true, tracker = true;
  std::string label() const;  // "all", "no tracker", "no camera, no tracker", ...
  // The replay tools' switches, declared on a program's command line:
  // --no-camera, --no-laser, --no-heights, --no-baro, --no-tracker.
  void declare_switches(hal::kit::CommandLine& cl);
};

struct FusionReplayOptions {
  FusionSources sources;
  hal::TimeNs period = 10'000'000;            // the loop's rate (100 Hz)
  hal::TimeNs autopilot_latency = 2'000'000;  // attitude, IMU
  hal::TimeNs baro_latency = 5'000'000;
  hal::TimeNs scan_latency = 60'000'000;      // the reply of a 100 ms sweep, measured from its middle
  hal::TimeNs camera_latency = 20'000'000;    // readout and transfer, before the odometer's own time
  std::string log_path;                       // write the estimator log here ("" : no log)
  // Start at the ground truth's velocity as well as its pose (else at rest).
  bool start_velocity_from_truth = true;
  // The fusion's configuration; empty: fusion_config_for(dataset, sources).
  std::optional<estimation::fusion::FusionConfig> config;
};

struct FusionReplayReport {
  std::string label;
  std::size_t steps = 0;
  estimation::evaluation::Trajectory estimate, truth;  // paired, one per step with ground truth
  // The estimator's claim at each pair (the fusion's position_valid, the
  // odometer's valid). Every figure below (paper, ATE, max, drift) is over
  // the pairs claimed valid only (estimation/evaluation/valid_time.hpp); the
  // rest is `invalid`, printed beside them.
  std::vector<bool> estimate_valid;
  estimation::evaluation::ValidTime invalid;
  estimation::evaluation::PaperErrors paper;
  double ate_m = 0.0;       // RMSE, no alignment (the run starts at the ground truth)
  // The filter's own estimate at its time (now minus the lag: everything up
  // to it fused, nothing predicted forward), against the truth there.
  estimation::evaluation::Trajectory estimate_filter, truth_filter;
  std::vector<bool> estimate_filter_valid;  // the step's position_valid
  estimation::evaluation::ValidTime invalid_filter;
  estimation::evaluation::PaperErrors paper_filter;
  double ate_filter_m = 0.0, max_error_filter_m = 0.0;
  double ate_se2_m = 0.0;
  double max_error_m = 0.0;
  double drift_percent = 0.0;
  double path_length_m = 0.0;
  double valid_fraction = 0.0;  // of steps with position_valid
  std::array<estimation::fusion::SourceStatus, estimation::fusion::kSourceCount> sources{};
  std::uint64_t late_inputs = 0, overflowed_inputs = 0;
  std::uint32_t resets = 0;
  // Inputs the fusion refused as contradicting themselves or the others, and
  // the plates it stepped over (at the end of the run).
  estimation::fusion::InputChecks checks;
  double vertical_valid_fraction = 0.0;  // of steps with vertical_valid
  estimation::evaluation::Percentiles step_us;  // wall-clock of one loop cycle
  std::uint64_t log_bytes = 0;
  std::uint64_t log_blocks_dropped = 0;
};

// The fusion's configuration for a dataset: the scanner's mounting, beams and
// mirrors from scan0/sensor.yaml.
estimation::fusion::FusionConfig fusion_config_for(const hal::replay::Dataset& d, const FusionSources& sources);

hal::kit::Result<FusionReplayReport> run_fusion_replay(const hal::replay::Dataset& d,
                                                         const std::vector<estimation::vo::OdometerOutput>& vo,
                                                         const FusionReplayOptions& options);

// Fills the report's figures (paper, ATE, SE(2) ATE, drift) from the pairs
// of estimate and truth whose estimate_valid is set, `invalid` from the
// rest, and the path length from the whole truth: what every replay that
// scores a fused estimate uses (fusion_replay, replay_hil). max_error_m is
// the caller's, kept over the valid pairs as they come.
void score_valid_time(FusionReplayReport& report);

// The camera odometer's own output scored like a fusion row (the paper's
// mean absolute errors, ATE without alignment, largest error) at its frame
// times against the ground truth there: the figure the camera-only fusion
// is compared with. Label "camera odometer (own)".
FusionReplayReport odometer_report(const hal::replay::Dataset& d,
                                   const std::vector<estimation::vo::OdometerOutput>& vo);

// The combinations --compare runs: all, then each source off, then the odometers alone.
std::vector<FusionSources> comparison_set();

nlohmann::json to_json(const FusionReplayReport& r);
std::string fusion_table(const std::vector<FusionReplayReport>& rows);
// One line per input fault the run saw ("" when none), for the replay's output.
std::string input_faults(const FusionReplayReport& r);

// The fused height over the plates on the floor (issue 17 part 5's measure,
// `fusion_replay --plates`). A plate is its box's x-y extent in the world
// frame (render.json's sensor_streams.hold.plates_under_path). A crossing is
// a run of consecutive steps whose true x-y lies within `margin` of one box;
// its move is the largest |e - e_before| from entering until `after` past
// leaving, e the fused z minus the true z, e_before the mean e over the
// `before` preceding the entry (the first e of the crossing when there is
// none). Steps within `after` of a step over a plate are "over the plates";
// the others are "off the plates".
struct PlateBox {
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
};
struct PlateCrossing {
  int plate = 0;
  double t_in = 0.0, t_out = 0.0;  // [s] from the first step
  double move_m = 0.0;
};
struct PlateMeasure {
  std::vector<PlateCrossing> crossings;
  double largest_move_m = 0.0;
  double max_error_over_m = 0.0;               // |e| over the plates
  double off_p50_m = 0.0, off_max_m = 0.0;     // |e| off them
};
PlateMeasure measure_plates(const estimation::evaluation::Trajectory& estimate,
                            const estimation::evaluation::Trajectory& truth, const std::vector<PlateBox>& plates,
                            double margin = 0.10, hal::TimeNs before = 1'000'000'000, hal::TimeNs after = 500'000'000);
// The plates of a rendered dataset from DATASET/render.json; an error when it
// is missing or names no plates list.
hal::kit::Result<std::vector<PlateBox>> read_plates(const std::string& dataset);
std::string plates_text(const PlateMeasure& m);

}  // namespace firmware::tools
