// libFuzzer target for the mission parser: any bytes must give a mission or
// an error naming what is wrong, never a crash, a hang or an exception; a
// mission it accepts has the fields it promises.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "control/mission/mission.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const hal::kit::Result<control::Mission> r =
      control::parse_mission(std::string_view(reinterpret_cast<const char*>(data), size));
  if (r.ok() == hal::kit::error_text(r).empty()) {
    // ok: no error; refused: a reason.
  } else {
    __builtin_trap();
  }
  if (r.ok()) {
    for (const control::Waypoint& w : r.value().waypoints) {
      if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z)) __builtin_trap();
    }
    // The validation must judge whatever the parser accepts, without throwing.
    (void)control::validate_mission(r.value(), control::MissionLimits{});
  }
  return 0;
}
