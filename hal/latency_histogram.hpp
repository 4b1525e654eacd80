#pragma once
// Fixed-size histogram of durations for loop timing: O(1) insert, no
// allocation, percentiles to within 1/16 of the value (log2 buckets with 16
// linear sub-buckets each), exact minimum and maximum.
#include <array>
#include <bit>
#include <cstdint>
#include <limits>

#include "hal/time.hpp"

namespace hal {

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 4;
  static constexpr int kSub = 1 << kSubBits;
  // Values below kSub ns fall in exact buckets; each octave above has kSub buckets.
  static constexpr int kOctaves = 40;  // up to 2^44 ns (about 4.9 hours)
  static constexpr int kBuckets = kSub + kOctaves * kSub;

  void record(TimeNs value) noexcept {
    if (value < 0) value = 0;
    ++buckets_[bucket_of(static_cast<std::uint64_t>(value))];
    ++count_;
    if (value > max_) max_ = value;
    if (value < min_) min_ = value;
    sum_ += value;
  }
  void reset() noexcept { *this = LatencyHistogram{}; }

  std::uint64_t count() const noexcept { return count_; }
  TimeNs max() const noexcept { return count_ ? max_ : 0; }
  TimeNs min() const noexcept { return count_ ? min_ : 0; }
  TimeNs mean() const noexcept { return count_ ? static_cast<TimeNs>(sum_ / static_cast<std::int64_t>(count_)) : 0; }

  // The value at quantile q in [0, 1]: the upper edge of the bucket holding it,
  // clamped to the observed maximum (so percentile(1.0) == max()).
  TimeNs percentile(double q) const noexcept {
    if (count_ == 0) return 0;
    if (q <= 0) return min_;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_) + 0.999999);
    std::uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
      seen += buckets_[static_cast<std::size_t>(b)];
      if (seen >= rank) {
        if (b == kBuckets - 1) return max_;  // the overflow bucket has no upper edge
        const TimeNs edge = upper_edge(b);
        return edge < max_ ? edge : max_;
      }
    }
    return max_;
  }

 private:
  static int bucket_of(std::uint64_t v) noexcept {
    if (v < kSub) return static_cast<int>(v);
    const int msb = 63 - std::countl_zero(v);  // >= kSubBits
    const int octave = msb - kSubBits + 1;
    if (octave > kOctaves) return kBuckets - 1;
    const int sub = static_cast<int>((v >> (msb - kSubBits)) & (kSub - 1));
    return kSub * octave + sub;
  }
  // Largest value that falls into bucket b.
  static TimeNs upper_edge(int b) noexcept {
    if (b < kSub) return b;
    const int octave = b / kSub;
    const int sub = b % kSub;
    const int shift = octave - 1;
    const std::uint64_t lo = (static_cast<std::uint64_t>(kSub + sub)) << shift;
    return static_cast<TimeNs>(lo + ((std::uint64_t{1} << shift) - 1));
  }

  std::array<std::uint32_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  TimeNs max_ = 0;
  TimeNs min_ = std::numeric_limits<TimeNs>::max();
  std::int64_t sum_ = 0;
};

}  // namespace hal
