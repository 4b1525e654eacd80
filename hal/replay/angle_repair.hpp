#pragma once
// Repairs an angle series (rad, wrapped to +-pi) that holds samples no real
// motion can produce: values beyond +-pi, and steps faster than max_rate.
// Both defects are in the real sFly 1LoopDown log: its Vicon yaw was resampled
// across the wrap (samples ramp 3.69 -> 0 -> -3.69, with ringing for about
// 100 ms either side) and its IMU yaw has one bad sample at its wrap.
// A series that is continuous as recorded (every step one motion can make) is
// an unwrapped angle, not a defect, whatever its range: it is left alone; in
// one that passes beyond +-pi smoothly, only the impossible steps are flagged.
//
// Flagged samples close together form a span, widened by `margin` samples on
// each side (to cover the ringing); each span is replaced by a bridge from the
// last good sample before it to the first good one after it. With a rate
// series (rad/s, same length) the bridge follows the integrated rate and
// spreads the end mismatch linearly; without one it is linear in the angle.
#include <cstddef>
#include <string>
#include <vector>

#include "hal/time.hpp"

namespace hal::replay {

struct AngleRepairOptions {
  double max_rate = 60.0;           // rad/s; 0.3 rad in 5 ms
  std::size_t margin = 0;           // samples replaced each side of a flagged span
  std::size_t resync_after = 20;    // consecutive step-flagged samples before a step is taken as real
};

struct AngleSpan {
  std::size_t first = 0;  // replaced samples [first, last]
  std::size_t last = 0;
};

struct AngleRepairReport {
  bool unwrapped = false;  // taken as an unwrapped angle (it passes beyond +-pi smoothly): values beyond pi are no defect
  std::size_t flagged = 0;
  std::size_t replaced = 0;
  std::vector<AngleSpan> spans;
};

// What a repair found and did, one line for Dataset::repairs: "WHAT: N
// impossible samples, M replaced in K span(s) [sample index first..last: ...]";
// with `applied` false (the repair turned off) "... M would be replaced ...,
// left as recorded".
std::string repair_text(const std::string& what, const AngleRepairReport& r, bool applied);

AngleRepairReport repair_angle_series(const std::vector<TimeNs>& t, std::vector<double>& angle,
                                      const std::vector<double>* rate, const AngleRepairOptions& options);

}  // namespace hal::replay
