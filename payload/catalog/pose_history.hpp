#pragma once
// The recent poses of the vehicle, so that a capture is tagged with the pose
// at its frame's exposure time rather than at the time the frame arrived. A
// fixed ring of samples (no heap after construction), filled and read by one
// thread (the camera thread: the estimation loop's samples reach it through a
// ring). at(t) interpolates between the two samples around t: position
// linearly, the angles along the short way round, the covariance and the
// sources of the nearer sample.
#include <array>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "hal/time.hpp"

namespace payload::catalog {

struct PoseSample {
  hal::TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // W [m]
  double roll = 0.0, pitch = 0.0, yaw = 0.0;           // [rad]
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  // of (x, y, z, yaw), as CaptureRecord's
  bool position_valid = false;
  std::uint32_t sources = 0;  // the caller's bit set of the sources in use
};

enum class PoseLookup : std::uint8_t {
  found,
  not_yet,   // t is after the newest sample: wait for the next one
  too_old,   // t is before the oldest sample kept
  empty,     // no sample yet
};

class PoseHistory {
 public:
  static constexpr std::size_t kCapacity = 64;  // 0.64 s at the estimation loop's 100 Hz

  // Samples come in time order; one older than the newest is ignored (false).
  bool add(const PoseSample& s) noexcept;
  PoseLookup at(hal::TimeNs t, PoseSample& out) const noexcept;
  std::size_t size() const noexcept { return count_; }
  hal::TimeNs newest() const noexcept;

 private:
  const PoseSample& nth(std::size_t i) const noexcept {  // 0 = oldest
    return samples_[(head_ + kCapacity - count_ + i) % kCapacity];
  }
  std::array<PoseSample, kCapacity> samples_{};
  std::size_t head_ = 0;  // where the next sample goes
  std::size_t count_ = 0;
};

}  // namespace payload::catalog
