#pragma once
// Plane angles in radians: wrapping, differences, degree conversion.
//
// wrap_angle(a) is exact: std::remainder by 2*pi (the double nearest 2 pi)
// is an exact IEEE operation, so an angle already in (-pi, pi] comes back
// bit for bit and every platform gives the same bits. NaN and +-infinity
// give NaN (there is no angle to wrap); callers that must not see NaN check
// std::isfinite first.
#include <cmath>
#include <numbers>

namespace hal::kit {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;  // exact: a power-of-two multiple
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// Into (-pi, pi]: pi stays pi, -pi becomes pi.
inline double wrap_angle(double a) noexcept {
  const double r = std::remainder(a, kTwoPi);  // in [-pi, pi]
  return r <= -kPi ? r + kTwoPi : r;
}

// The signed shortest turn from `from` to `to`, in (-pi, pi].
inline double angle_difference(double to, double from) noexcept { return wrap_angle(to - from); }

// From a0 toward a1 by the fraction s of the shorter way round, wrapped.
inline double interpolate_angle(double a0, double a1, double s) noexcept {
  return wrap_angle(a0 + s * angle_difference(a1, a0));
}

constexpr double deg_to_rad(double deg) noexcept { return deg * kRadPerDeg; }
constexpr double rad_to_deg(double rad) noexcept { return rad * kDegPerRad; }

}  // namespace hal::kit
