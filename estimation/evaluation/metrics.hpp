#pragma once
// Accuracy and timing figures of an odometer against ground truth.
//
// paper_errors: the reference paper's Table 1, the mean absolute error in x,
//   in y (cm) and in yaw (degrees, wrapped), over all associated poses. The
//   estimate is expected to start at the ground truth's first pose (no
//   alignment is done).
// ate_rmse: root mean square of the position error. Alignment::none compares
//   as is (xy only); Alignment::se2 first fits the best planar rotation and
//   translation (xy only, the odometer's own degrees of freedom);
//   Alignment::se3 fits the best rigid motion in 3D (xyz). No scale.
// drift_percent: horizontal end-point error over the ground truth's horizontal
//   path length, in %.
#include <utility>
#include <vector>

#include "estimation/evaluation/trajectory.hpp"

namespace estimation::evaluation {

// Pairs (i in a, j in b) of the nearest timestamps, |dt| <= max_dt, in order.
std::vector<std::pair<std::size_t, std::size_t>> associate(const Trajectory& a, const Trajectory& b, TimeNs max_dt);

struct PaperErrors {
  std::size_t n = 0;
  double x_cm = 0.0, y_cm = 0.0, yaw_deg = 0.0;
};
PaperErrors paper_errors(const Trajectory& estimate, const Trajectory& truth);  // same length, paired

enum class Alignment { none, se2, se3 };
const char* to_string(Alignment a);
double ate_rmse(const Trajectory& estimate, const Trajectory& truth, Alignment alignment);

double path_length_xy(const Trajectory& truth);
double drift_percent(const Trajectory& estimate, const Trajectory& truth);

struct Percentiles {
  std::size_t n = 0;
  double mean = 0.0, p50 = 0.0, p90 = 0.0, p99 = 0.0, max = 0.0;
};
// Linear interpolation between order statistics (q * (n - 1)).
double percentile(std::vector<double> values, double q);
Percentiles percentiles(const std::vector<double>& values);

}  // namespace estimation::evaluation
