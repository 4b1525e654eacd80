#pragma once
// Time in the flight software: signed 64-bit nanoseconds on a monotonic clock.
// Every sample carries the time it was measured, not the time it was read.
#include <cstdint>

namespace hal {

using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerUs = 1'000;
inline constexpr TimeNs kNsPerMs = 1'000'000;
inline constexpr TimeNs kNsPerS = 1'000'000'000;

constexpr TimeNs period_from_hz(double hz) { return static_cast<TimeNs>(1e9 / hz + 0.5); }
constexpr double to_seconds(TimeNs t) { return static_cast<double>(t) * 1e-9; }
constexpr TimeNs from_seconds(double s) { return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

}  // namespace hal
