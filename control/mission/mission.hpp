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
//   command or a complex item is rejected by name.
//   Global frames (what QGroundControl's map writes): 0 MAV_FRAME_GLOBAL
//   (altitude above mean sea level), 3 GLOBAL_RELATIVE_ALT (above home) and
//   10 GLOBAL_TERRAIN_ALT (above the ground, here the hold's floor), with
//   latitude, longitude and altitude in params[4..6] or, as older files
//   write them, in a "coordinate" array [lat, lon, alt] beside 4 or 7
//   params. They are projected on the hold through its reference point
//   (GeoReference below; the vehicle description's `reference`); without
//   one a global item is refused naming the frame.
//
// The same item conversion (PlanBuilder) takes the ground link's uploaded
// MISSION_ITEM_INTs, so a mission from the air and one from a file are the
// same mission.
//
// Both parsers name the offending item and field in their error.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "control/failsafe/failsafe.hpp"
#include "hal/kit/result.hpp"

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

// The hold's reference point: where W's origin (on the hold's floor) is on
// the Earth. W's x points north, y west, z up (the ground link's to_ned:
// NED = (x, -y, -z)). Positions are projected flat about the reference
// (WGS-84's meridian and prime-vertical radii at its latitude): over a
// hold of tens of metres the error is far below a millimetre.
struct GeoReference {
  double latitude_deg = 0, longitude_deg = 0;  // WGS-84
  double altitude_m = 0;                       // of the floor, above mean sea level
};

// MAV_FRAME values (common.xml) the items may use.
enum MavFrame : int {
  kFrameGlobal = 0, kFrameLocalNed = 1, kFrameMission = 2, kFrameGlobalRelativeAlt = 3, kFrameLocalEnu = 4,
  kFrameGlobalInt = 5, kFrameGlobalRelativeAltInt = 6, kFrameGlobalTerrainAlt = 10, kFrameGlobalTerrainAltInt = 11,
};
bool is_global_frame(int frame);
// A global position (frame 0, 3, 10 or their _INT twins 5, 6, 11) in W.
// False (and x, y, z untouched) for any other frame or a non-finite input.
bool project_global(const GeoReference& ref, int frame, double lat_deg, double lon_deg, double alt_m, double& x,
                    double& y, double& z);
// The inverse for frame 0: W to latitude, longitude and altitude above mean sea level.
void geodetic_of(const GeoReference& ref, double x, double y, double z, double& lat_deg, double& lon_deg,
                 double& alt_m);

// One mission item as MAVLink and a .plan carry it: a MAV_CMD, its frame and
// its 7 parameters (params[4..6]: x, y, z in metres for a local frame;
// latitude, longitude [deg] and altitude [m] for a global one).
struct PlanItem {
  int command = 0;
  int frame = 0;
  double params[7] = {};
};

// A refused item: the field named and why (static strings, so the ground
// link can report it without allocating). ok() when field is null.
struct PlanItemError {
  const char* field = nullptr;
  const char* what = nullptr;
  bool ok() const { return field == nullptr; }
};

// Builds a Mission item by item (22 NAV_TAKEOFF first, 16 NAV_WAYPOINT,
// 21 NAV_LAND last, 2000/203 capture at the previous waypoint, 178 speed).
// Allocates nothing while `out`'s waypoint vector has room.
class PlanBuilder {
 public:
  // Clears `out` (keeping its capacity). ref: null when none is configured.
  PlanBuilder(Mission& out, const GeoReference* ref);
  PlanItemError add(const PlanItem& item);
  // After the last item: the mission needs its take-off.
  PlanItemError finish() const;
  // The waypoint the next item would add (for the error's "item 3 (waypoint 2)").
  std::size_t waypoints() const;

 private:
  Mission& m_;
  const GeoReference* ref_;
  bool have_takeoff_ = false;
  bool landed_ = false;
};


// A mission file is at most this large (the Atom board has about 1 GB).
inline constexpr std::size_t kMaxMissionBytes = 1u << 20;

// Detects the format from the content. Strict: an unknown key (at any level
// this reader knows) or version is refused with the key named, a JSON error
// with its line and column, more than kMaxMissionBytes with the size.
// ref: the hold's reference point for a .plan's global frames (null: none).
hal::kit::Result<Mission> parse_mission(std::string_view json_text, const GeoReference* ref = nullptr);
// Regular files only.
hal::kit::Result<Mission> load_mission_file(const std::string& path, const GeoReference* ref = nullptr);

struct MissionLimits {
  Geofence fence;               // every waypoint must be inside it (with its margin)
  double clearance = 0.5;       // and this much further in, so arriving there never trips the fence [m]
  double min_height = 0.5;      // waypoints and take-off at least this high [m]
  double max_speed = 2.0;       // [m/s]
  double max_hold_s = 600;
  std::size_t max_waypoints = 256;
};

// Ok when the mission is acceptable, else the first problem, naming the
// waypoint index and field (e.g. "item 3 (waypoint 2): field 'z': ...").
hal::kit::Status validate_mission(const Mission& m, const MissionLimits& limits);

}  // namespace control
