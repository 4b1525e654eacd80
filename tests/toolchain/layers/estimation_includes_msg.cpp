// A file of the estimation layer that includes what estimation may: its own
// headers, the shared messages and hal's core. It must compile with an
// estimation library's include path.
#include "estimation/loop/estimation_loop.hpp"
#include "hal/msg/autopilot.hpp"
#include "hal/msg/can_sensors.hpp"
#include "hal/msg/estimate.hpp"
#include "hal/msg/laser_scan.hpp"
#include "hal/rate_executive.hpp"
#include "hal/triple_buffer.hpp"

estimation::fusion::HeightInput layer_probe(const msg::HeightSample& baro) {
  return estimation::loop::to_fusion(baro);
}
