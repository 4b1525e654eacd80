#pragma once
// Values of the dataset streams at an arbitrary time (a camera frame's
// timestamp): linear for height, linear with wrap for angles, slerp for
// ground-truth orientation. Outside a stream's time span, or across a gap
// longer than max_gap, there is no value.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "hal/kit/angles.hpp"
#include "hal/replay/dataset.hpp"

namespace hal::replay {

inline constexpr TimeNs kDefaultMaxGap = 250 * kNsPerMs;

// Index i with samples[i].t <= t <= samples[i+1].t and the fraction within,
// or nothing outside the span or over a gap.
struct Bracket {
  std::size_t i = 0;
  double s = 0.0;
};

template <class Sample>
std::optional<Bracket> bracket(const std::vector<Sample>& samples, TimeNs t, TimeNs max_gap = kDefaultMaxGap) {
  if (samples.empty() || t < samples.front().t || t > samples.back().t) return std::nullopt;
  // First sample at or after t; an exact hit needs no neighbour.
  auto it = std::lower_bound(samples.begin(), samples.end(), t, [](const Sample& x, TimeNs v) { return x.t < v; });
  const std::size_t hi = static_cast<std::size_t>(it - samples.begin());
  if (samples[hi].t == t) return Bracket{hi, 0.0};
  const std::size_t lo = hi - 1;  // hi > 0 since t > front().t
  const TimeNs dt = samples[hi].t - samples[lo].t;
  if (dt > max_gap) return std::nullopt;
  const double s = static_cast<double>(t - samples[lo].t) / static_cast<double>(dt);
  return Bracket{lo, s};
}

std::optional<AttitudeSample> attitude_at(const std::vector<AttitudeSample>& s, TimeNs t,
                                          TimeNs max_gap = kDefaultMaxGap);
std::optional<double> height_at(const std::vector<HeightSample>& s, TimeNs t, TimeNs max_gap = kDefaultMaxGap);
std::optional<PoseSample> pose_at(const std::vector<PoseSample>& s, TimeNs t, TimeNs max_gap = kDefaultMaxGap);

// Roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation and back.
Eigen::Vector3d rpy_from_quaternion(const Eigen::Quaterniond& q);
Eigen::Quaterniond quaternion_from_rpy(double roll, double pitch, double yaw);

// The IMU samples with t0 < t <= t1 (for integrating gyro rates between two frames).
std::vector<ImuSample> imu_between(const std::vector<ImuSample>& imu, TimeNs t0, TimeNs t1);

}  // namespace hal::replay
