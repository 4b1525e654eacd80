#include "payload/catalog/pose_history.hpp"

#include <cmath>
#include <numbers>

namespace payload::catalog {

namespace {

double wrap(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

double lerp_angle(double a, double b, double f) { return wrap(a + f * wrap(b - a)); }

}  // namespace

bool PoseHistory::add(const PoseSample& s) noexcept {
  if (count_ > 0 && s.t < newest()) return false;
  samples_[head_] = s;
  head_ = (head_ + 1) % kCapacity;
  if (count_ < kCapacity) ++count_;
  return true;
}

hal::TimeNs PoseHistory::newest() const noexcept { return count_ == 0 ? 0 : nth(count_ - 1).t; }

PoseLookup PoseHistory::at(hal::TimeNs t, PoseSample& out) const noexcept {
  if (count_ == 0) return PoseLookup::empty;
  if (t > nth(count_ - 1).t) return PoseLookup::not_yet;
  if (t < nth(0).t) return PoseLookup::too_old;
  // The first sample at or after t (binary search over the ring's order).
  std::size_t lo = 0, hi = count_ - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (nth(mid).t < t) lo = mid + 1;
    else hi = mid;
  }
  const PoseSample& b = nth(lo);
  if (b.t == t || lo == 0) {
    out = b;
    out.t = t;
    return PoseLookup::found;
  }
  const PoseSample& a = nth(lo - 1);
  const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  const PoseSample& nearer = f < 0.5 ? a : b;
  out = nearer;
  out.t = t;
  out.position = a.position + f * (b.position - a.position);
  out.roll = lerp_angle(a.roll, b.roll, f);
  out.pitch = lerp_angle(a.pitch, b.pitch, f);
  out.yaw = lerp_angle(a.yaw, b.yaw, f);
  out.position_valid = a.position_valid && b.position_valid;
  return PoseLookup::found;
}

}  // namespace payload::catalog
