#include "drivers/ueye/exposure_control.hpp"

#include <algorithm>
#include <cmath>

namespace drivers::ueye {

double mean_brightness(const std::uint8_t* data, std::uint32_t width, std::uint32_t height, std::uint32_t stride,
                       std::uint32_t step) noexcept {
  if (data == nullptr || width == 0 || height == 0) return 0.0;
  if (step == 0) step = 1;
  std::uint64_t sum = 0;
  std::uint64_t n = 0;
  for (std::uint32_t y = step / 2; y < height; y += step) {
    const std::uint8_t* row = data + static_cast<std::size_t>(y) * stride;
    for (std::uint32_t x = step / 2; x < width; x += step) sum += row[x];
    n += (width - step / 2 + step - 1) / step;
  }
  return n == 0 ? 0.0 : static_cast<double>(sum) / static_cast<double>(n);
}

ExposureSetting next_exposure(const ExposureControlConfig& c, const ExposureSetting& current, double mean) noexcept {
  if (std::fabs(mean - c.target_mean) <= c.deadband * c.target_mean) return current;
  double ratio = c.target_mean / std::max(mean, 1.0);
  if (mean >= 254.0) ratio = std::min(ratio, 0.5);  // saturated: the true level is unknown, halve
  ratio = std::clamp(ratio, 1.0 / c.max_step, c.max_step);
  const double factor = std::pow(ratio, c.loop_gain);
  const double total = static_cast<double>(current.exposure) * (1.0 + current.gain * c.gain_per_unit);
  const double want = total * factor;
  const double base = 1.0 + c.min_gain * c.gain_per_unit;
  const double exposure = std::clamp(want / base, static_cast<double>(c.min_exposure), static_cast<double>(c.max_exposure));
  const double gain_factor = want / exposure;
  const auto gain = static_cast<std::int32_t>(std::lround((gain_factor - 1.0) / c.gain_per_unit));
  ExposureSetting next;
  next.exposure = static_cast<hal::TimeNs>(std::llround(exposure));
  next.gain = std::clamp(gain, c.min_gain, c.max_gain);
  return next;
}

}  // namespace drivers::ueye
