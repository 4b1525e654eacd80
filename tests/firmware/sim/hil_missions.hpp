#pragma once
// Missions the hardware-in-the-loop tests fly.
#include "control/mission/mission.hpp"

namespace hil_missions {

// Take off to 1.5 m, one waypoint 2 m away with a capture and a 1 s hold, land.
inline control::Mission short_hop() {
  control::Mission m;
  m.takeoff_height = 1.5;
  m.speed = 0.8;
  m.waypoints = {{4.0, 2.5, 1.5, 0.0, 1.0, true}};
  return m;
}

}  // namespace hil_missions
