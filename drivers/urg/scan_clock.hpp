#pragma once
// Maps the URG's own clock (milliseconds, 24 bits, wraps every 4.66 h) onto
// the host's monotonic clock, so a scan carries the host time at which it was
// measured rather than the time it was read.
//
// Each reply gives a pair (sensor time s, host arrival time h). h - s is the
// clock offset plus a transport delay that is never negative and varies (USB
// polling, scheduling). So the offset is the lower envelope of h - s: the
// minimum over blocks of samples, and its slope over the last blocks is the
// relative drift of the two clocks. A stamp is s + offset(s), never later
// than the arrival.
#include <array>
#include <cstdint>

#include "hal/time.hpp"

namespace drivers::urg {

class ScanClock {
 public:
  static constexpr int kSamplesPerBlock = 10;  // 1 s of scans
  static constexpr int kBlocks = 30;  // a 30 s baseline for the drift
  static constexpr int kMinBlocksForDrift = 4;
  static constexpr double kMaxDriftPpm = 2000.0;

  // Host time of a sensor timestamp that arrived at host_arrival.
  hal::TimeNs map(std::uint32_t sensor_ms, hal::TimeNs host_arrival) noexcept;
  // The sensor restarted (reconnect, reset): forget everything.
  void reset() noexcept;

  // Current estimate: host time = sensor time + offset_ns() (at the latest sample).
  hal::TimeNs offset_ns() const noexcept { return last_offset_; }
  // Sensor clock rate error relative to the host, parts per million
  // (positive: the host clock runs faster than the sensor's).
  double drift_ppm() const noexcept { return slope_ * 1e6; }
  std::uint64_t wraps() const noexcept { return wraps_; }
  std::uint64_t jumps() const noexcept { return jumps_; }  // backward jumps that forced a reset

 private:
  void fit() noexcept;

  bool started_ = false;
  std::uint32_t last_raw_ = 0;
  std::int64_t sensor_ms_ = 0;  // unwrapped
  std::uint64_t wraps_ = 0;
  std::uint64_t jumps_ = 0;
  // Current block: minimum offset and its sensor time.
  int block_count_ = 0;
  hal::TimeNs block_min_ = 0;
  hal::TimeNs block_min_s_ = 0;
  // Finished blocks (ring).
  std::array<hal::TimeNs, kBlocks> min_offset_{};
  std::array<hal::TimeNs, kBlocks> min_s_{};
  int blocks_ = 0;
  int next_block_ = 0;
  // Fitted line: offset(s) = base_ + intercept_ + slope_ * (s - ref_s_).
  bool have_fit_ = false;
  hal::TimeNs base_ = 0;
  double intercept_ = 0.0;
  double slope_ = 0.0;
  hal::TimeNs ref_s_ = 0;
  hal::TimeNs last_offset_ = 0;
};

}  // namespace drivers::urg
