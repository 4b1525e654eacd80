#pragma once
// A mission: take off to a height, fly a list of waypoints (hold, capture
// images), land. Read from a file in one of two JSON formats:
//
// Ours ("format": "inspection-mav-mission"):
//   { "format": "inspection-mav-mission", "version": 1,
//     "takeoff_height": 1.5,                          [m]
//     "speed": 1.0,                                   optional cruise speed [m/s]
//     "land": true,                                   optional, default true
//     "waypoints": [ {"x": 4, "y": 3, "z": 2, "yaw_deg": 90, "hold_s": 3, "capture": true}, ... ] }
//
// QGroundControl's .plan ("fileType": "Plan"), mission.items of type
// "SimpleItem" in a local frame (x, y, z in metres in params[4..6]):
//   frame 1 MAV_FRAME_LOCAL_NED (x north, y east, z down: we map to our
//   z-up world as (x, -y, -z)), frame 4 MAV_FRAME_LOCAL_ENU (taken as is).
//   command 22 NAV_TAKEOFF (z = take-off height), 16 NAV_WAYPOINT (params[0]
//   hold [s], params[3] yaw [deg]), 21 NAV_LAND (ends the mission),
//   2000 IMAGE_START_CAPTURE and 203 DO_DIGICAM_CONTROL (capture at the
//   previous waypoint), 178 DO_CHANGE_SPEED (params[1] speed). Any other
//   command, a global frame or a complex item is rejected by name.
//
// Both parsers name the offending item and field in their error.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "control/failsafe/failsafe.hpp"

namespace control {

struct Waypoint {
  double x = 0, y = 0, z = 0;  // W [m]
  double yaw = 0;              // [rad]
  double hold_s = 0;           // time to hold once there [s]
  bool capture = false;        // request pose-tagged images here
};

struct Mission {
  double takeoff_height = 1.5;  // [m]
  double speed = 1.0;           // cruise speed [m/s]
  bool land = true;             // land at the end (else hold at the last waypoint)
  std::vector<Waypoint> waypoints;
};

struct MissionParseResult {
  bool ok = false;
  Mission mission;
  std::string error;  // e.g. "item 3 (waypoint 2): field 'z': must be a number"
};

// A mission file is at most this large (the Atom board has about 1 GB).
inline constexpr std::size_t kMaxMissionBytes = 1u << 20;

// Detects the format from the content. Strict: an unknown key (at any level
// this reader knows) or version is refused with the key named, a JSON error
// with its line and column, more than kMaxMissionBytes with the size.
MissionParseResult parse_mission(std::string_view json_text);
// Regular files only.
MissionParseResult load_mission_file(const std::string& path);

struct MissionLimits {
  Geofence fence;               // every waypoint must be inside it (with its margin)
  double clearance = 0.5;       // and this much further in, so arriving there never trips the fence [m]
  double min_height = 0.5;      // waypoints and take-off at least this high [m]
  double max_speed = 2.0;       // [m/s]
  double max_hold_s = 600;
  std::size_t max_waypoints = 256;
};

// Empty string when the mission is acceptable, else the first problem,
// naming the waypoint index and field.
std::string validate_mission(const Mission& m, const MissionLimits& limits);

}  // namespace control
