#pragma once
// Automatic exposure for the ground camera, as plain functions: the mean
// brightness of a frame (on a sparse grid of pixels, so it costs little), and
// the next exposure/gain from it. Exposure is preferred to gain (less noise);
// gain rises only once exposure is at its maximum (kept short for motion
// blur), and falls first when the image is too bright.
#include <cstdint>

#include "hal/time.hpp"

namespace drivers::ueye {

struct ExposureSetting {
  hal::TimeNs exposure = 5 * hal::kNsPerMs;
  std::int32_t gain = 0;
  bool operator==(const ExposureSetting&) const = default;
};

struct ExposureControlConfig {
  double target_mean = 100.0;  // grey level the controller aims for
  double deadband = 0.08;      // relative error tolerated without a change
  double loop_gain = 0.7;      // exponent on the brightness ratio (1: one-step correction)
  double max_step = 2.0;       // at most x2 or /2 per frame
  hal::TimeNs min_exposure = 100 * hal::kNsPerUs;
  hal::TimeNs max_exposure = 20 * hal::kNsPerMs;
  std::int32_t min_gain = 0;
  std::int32_t max_gain = 100;
  double gain_per_unit = 0.02;  // brightness factor 1 + gain * gain_per_unit
};

// Mean grey level over every `step`-th pixel of every `step`-th row.
double mean_brightness(const std::uint8_t* data, std::uint32_t width, std::uint32_t height, std::uint32_t stride,
                       std::uint32_t step) noexcept;

ExposureSetting next_exposure(const ExposureControlConfig& config, const ExposureSetting& current,
                              double mean) noexcept;

}  // namespace drivers::ueye
