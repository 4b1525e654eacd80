#pragma once
// Scoring only where the estimate claimed to be valid. A replay pairs each
// estimate with the ground truth and with the estimator's own claim
// (the fusion's position_valid, the odometer's valid); the accuracy figures
// (the paper's errors, ATE, drift, the largest error) are computed over the
// pairs it claimed valid only, and the time it did not claim is reported
// beside them: a position flagged invalid while the vehicle held still must
// not show up as a 9 m error, nor may it be hidden.
//
// Time of a sample: from its stamp to the next one's (the last sample: the
// interval before it; a single sample: none).
#include <cstddef>
#include <string>
#include <vector>

#include "estimation/evaluation/trajectory.hpp"

namespace estimation::evaluation {

struct ValidTime {
  std::size_t samples = 0, invalid_samples = 0;
  double total_s = 0.0, invalid_s = 0.0;
  double longest_invalid_s = 0.0;     // the longest run of invalid samples
  double longest_invalid_from_s = 0.0;  // where it starts, seconds after the first sample
  double invalid_percent() const noexcept { return total_s > 0.0 ? 100.0 * invalid_s / total_s : 0.0; }
};

// `valid[i]` is the claim of sample i of `stamps` (same length; a shorter
// `valid` counts the rest as invalid).
ValidTime valid_time(const Trajectory& stamps, const std::vector<bool>& valid);

// The pairs (estimate[i], truth[i]) whose claim is valid, in order.
struct ValidPairs {
  Trajectory estimate, truth;
};
ValidPairs valid_pairs(const Trajectory& estimate, const Trajectory& truth, const std::vector<bool>& valid);

// "invalid 3.20 s of 32.00 s (10.0 %), longest 2.10 s from 12.30 s" ("invalid
// 0.00 s of 32.00 s (0.0 %)" when none was).
std::string valid_time_text(const ValidTime& v);

}  // namespace estimation::evaluation
