#include "drivers/urg/scan_clock.hpp"

namespace drivers::urg {

void ScanClock::reset() noexcept { *this = ScanClock{}; }

hal::TimeNs ScanClock::map(std::uint32_t sensor_ms, hal::TimeNs host_arrival) noexcept {
  sensor_ms &= 0xFFFFFFu;
  if (!started_) {
    started_ = true;
    sensor_ms_ = sensor_ms;
  } else {
    const std::uint32_t delta = (sensor_ms - last_raw_) & 0xFFFFFFu;
    if (delta > 0x800000u) {  // more than 2.3 h "ahead": really a step backwards
      const std::uint64_t w = wraps_;
      const std::uint64_t j = jumps_ + 1;
      reset();
      wraps_ = w;
      jumps_ = j;
      return map(sensor_ms, host_arrival);
    }
    if (sensor_ms < last_raw_) ++wraps_;
    sensor_ms_ += delta;
  }
  last_raw_ = sensor_ms;
  const hal::TimeNs s = sensor_ms_ * hal::kNsPerMs;
  const hal::TimeNs observed = host_arrival - s;

  if (block_count_ == 0 || observed < block_min_) {
    block_min_ = observed;
    block_min_s_ = s;
  }
  if (++block_count_ == kSamplesPerBlock) {
    min_offset_[static_cast<std::size_t>(next_block_)] = block_min_;
    min_s_[static_cast<std::size_t>(next_block_)] = block_min_s_;
    next_block_ = (next_block_ + 1) % kBlocks;
    if (blocks_ < kBlocks) ++blocks_;
    block_count_ = 0;
    fit();
  }

  hal::TimeNs offset = 0;
  if (!have_fit_) {
    offset = block_min_;  // first second: the lowest offset seen so far
  } else {
    offset = base_ + static_cast<hal::TimeNs>(intercept_ + slope_ * static_cast<double>(s - ref_s_));
    // A sample below the envelope proves the estimate too high right now.
    if (block_count_ > 0 && block_min_ < offset) offset = block_min_;
  }
  last_offset_ = offset;
  const hal::TimeNs stamp = s + offset;
  return stamp < host_arrival ? stamp : host_arrival;
}

void ScanClock::fit() noexcept {
  if (blocks_ == 1) {
    have_fit_ = true;
    ref_s_ = min_s_[0];
    base_ = min_offset_[0];
    intercept_ = 0.0;
    slope_ = 0.0;
    return;
  }
  // Least squares over the block minima, relative to the newest block so the
  // doubles stay small.
  const std::size_t newest = static_cast<std::size_t>((next_block_ + kBlocks - 1) % kBlocks);
  const hal::TimeNs rs = min_s_[newest];
  const hal::TimeNs ro = min_offset_[newest];
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < blocks_; ++i) {
    const double x = static_cast<double>(min_s_[static_cast<std::size_t>(i)] - rs);
    const double y = static_cast<double>(min_offset_[static_cast<std::size_t>(i)] - ro);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double n = blocks_;
  const double den = n * sxx - sx * sx;
  // Two or three blocks are too short a baseline for a slope (their minima
  // jitter by milliseconds); and no crystal drifts more than kMaxDriftPpm.
  double slope = (blocks_ >= kMinBlocksForDrift && den > 0.0) ? (n * sxy - sx * sy) / den : 0.0;
  const double max_slope = kMaxDriftPpm * 1e-6;
  slope = slope > max_slope ? max_slope : (slope < -max_slope ? -max_slope : slope);
  // The line through the minima sits above the envelope by their jitter: move
  // it down onto the lowest of them.
  double intercept = 0.0;
  for (int i = 0; i < blocks_; ++i) {
    const double x = static_cast<double>(min_s_[static_cast<std::size_t>(i)] - rs);
    const double y = static_cast<double>(min_offset_[static_cast<std::size_t>(i)] - ro);
    const double c = y - slope * x;
    if (i == 0 || c < intercept) intercept = c;
  }
  have_fit_ = true;
  ref_s_ = rs;
  slope_ = slope;
  base_ = ro;
  intercept_ = intercept;
}

}  // namespace drivers::urg
