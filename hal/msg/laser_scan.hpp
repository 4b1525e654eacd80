#pragma once
// One scan of the URG laser, in SI units, as the estimators take it. Fixed
// capacity (no heap per scan): it is copied through a hal::SpscRing.
// drivers/urg's UrgDriver fills it, estimation/loop converts it.
#include <array>
#include <cstdint>

#include "hal/time.hpp"

namespace msg {

inline constexpr std::size_t kMaxScanSteps = 769;  // URG-04LX-UG01: steps 0..768

// Per-beam flags.
inline constexpr std::uint8_t kBeamValid = 0x01;    // range_m holds a measurement
inline constexpr std::uint8_t kBeamMirrorA = 0x02;  // beam deflected by the first mirror
inline constexpr std::uint8_t kBeamMirrorB = 0x04;  // beam deflected by the second mirror

struct LaserScan {
  hal::TimeNs stamp_ns = 0;         // host time of the sensor's timestamp (start of the scan)
  hal::TimeNs arrival_ns = 0;       // host time the whole reply had arrived
  std::uint32_t sensor_time_ms = 0; // the sensor's raw 24-bit timestamp
  std::uint64_t sequence = 0;       // scans published since the driver started
  hal::TimeNs scan_period_ns = 0;   // one revolution (100 ms)
  hal::TimeNs step_period_ns = 0;   // time between two consecutive steps
  std::uint16_t first_step = 0;     // device step of beam 0
  std::uint16_t count = 0;          // beams used in the arrays below
  // Beam i is at angle_rad[i] (0 straight ahead, positive counter-clockwise
  // seen from above, i.e. towards the scanner's y axis, left).
  std::array<float, kMaxScanSteps> angle_rad{};
  // Metres; NaN where the beam is not valid.
  std::array<float, kMaxScanSteps> range_m{};
  // The device's value: millimetres, or an error code < 20 (0 no echo,
  // 18 strong reflector, 19 not measurable, ...).
  std::array<std::uint16_t, kMaxScanSteps> raw{};
  std::array<std::uint8_t, kMaxScanSteps> flags{};
};

}  // namespace msg
