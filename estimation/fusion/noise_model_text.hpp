#pragma once
// A source's increment-noise model as the tools take it on their command
// lines, "SCALE,PER_METRE,PER_RADIAN[,FLOOR_XY,FLOOR_YAW]" (fusion_replay
// --camera-noise and --laser-noise, hil_tables --camera-noise): the claimed
// sigma of an increment is SCALE * (PER_METRE * its length + PER_RADIAN * its
// turn), floored at FLOOR_XY (x and y) and FLOOR_YAW; without the floors the
// configuration's stay. Scale > 0, the others >= 0.
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "estimation/fusion/fusion_core.hpp"
#include "hal/kit/number_text.hpp"

namespace estimation::fusion {

// scale, per metre, per radian, floor x-y, floor yaw (the floors < 0: not given).
using NoiseModel = std::array<double, 5>;

inline constexpr const char* kNoiseModelSyntax =
    "needs SCALE,PER_METRE,PER_RADIAN[,FLOOR_XY,FLOOR_YAW], scale > 0, the others >= 0";

// The model, or nothing when the text is not one (kNoiseModelSyntax says why).
inline std::optional<NoiseModel> parse_noise_model(std::string_view v) {
  NoiseModel n{0.0, 0.0, 0.0, -1.0, -1.0};
  std::size_t k = 0, start = 0;
  for (;;) {
    const auto comma = v.find(',', start);
    if (k == n.size()) return std::nullopt;
    const auto x = hal::kit::parse_double(v.substr(start, comma == std::string_view::npos ? v.npos : comma - start));
    if (!x || *x < 0) return std::nullopt;
    n[k++] = *x;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if ((k != 3 && k != 5) || !(n[0] > 0)) return std::nullopt;
  return n;
}

inline void apply_camera_noise(FusionConfig& c, const NoiseModel& n) {
  c.ground_camera_scale = n[0];
  c.ground_camera_per_metre = n[1];
  c.ground_camera_per_radian = n[2];
  if (n[3] >= 0.0) c.ground_camera_floor = {n[3], n[3], n[4]};
}

inline void apply_laser_noise(FusionConfig& c, const NoiseModel& n) {
  c.laser_scale = n[0];
  c.laser_per_metre = n[1];
  c.laser_per_radian = n[2];
  if (n[3] >= 0.0) c.laser_floor = {n[3], n[3], n[4]};
}

}  // namespace estimation::fusion
