#pragma once
// A 3D cargo hold for the simulated laser scanner: the inside of a box (four
// vertical walls, the floor at z = 0, a ceiling), web frames (vertical ribs
// standing out of the walls), pillars, clutter standing on the floor, and low
// plates lying on it; and a ray caster that finds the first surface a ray
// meets, with its normal (for the scanner's grazing-incidence cut-off).
//
// Generated from a seed around a flight: the walls stand `margin` beyond the
// flight's x-y extent, so that a URG-04LX (5.6 m) sees them; pillars and
// clutter stand between the flight and the walls, never in the flight's way;
// the plates lie under the flight path (the camera renders a flat floor, so
// the plates exist for the laser only: the mirror beams see them as the short
// "clutter on the floor" readings the height estimator has to reject).
//
// Frames (DESIGN.md): world W, z up, floor at z = 0. Metres.
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace hal::sim::laser {

struct Box {  // axis-aligned solid
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
};

struct Pillar {  // vertical cylinder from the floor to the ceiling
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.15;
};

struct HoldSpec {
  std::uint64_t seed = 1;
  double margin = 2.0;            // walls this far beyond the flight's x-y extent [m] ...
  double margin_jitter = 0.3;     // ... +- this much per wall
  double ceiling = 4.0;           // [m] (raised to 1.5 m above the highest flight point if lower)
  double frame_spacing = 0.85;    // web frames along every wall, every ... [m]
  double frame_spacing_jitter = 0.1;
  double frame_depth = 0.3;       // how far a frame stands out of the wall [m] ...
  double frame_depth_jitter = 0.05;
  double frame_thickness = 0.12;  // along the wall [m]
  int pillars = 2;                // round, floor to ceiling, radius 0.12-0.2 m
  int clutter = 4;                // boxes on the floor, 0.3-0.7 m wide, 0.2-2.0 m high (the taller ones cut the scan plane)
  double keep_clear = 0.5;        // pillars and clutter stay this far from the flight's extent [m]
  int floor_plates = 2;           // under the flight path, 0.4-0.8 m wide, 0.05-0.15 m high
  double max_plate_cover = 0.15;  // the plates lie under at most this fraction of the (airborne) path
};

struct CargoHold {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // inner faces of the walls
  double ceiling = 0;
  std::vector<Box> frames;   // web frames (ribs), floor to ceiling
  std::vector<Pillar> pillars;
  std::vector<Box> clutter;  // standing on the floor
  std::vector<Box> plates;   // low, lying on the floor under the flight path
};

// `path`: positions of the flight (ground truth), for the extent and the plates.
CargoHold make_hold(const HoldSpec& spec, const std::vector<Eigen::Vector3d>& path);
// The structure of `spec` (its seed, frames, pillars, clutter; plates under
// `path`) inside the walls, floor and ceiling of a simulated vehicle's box
// [box_min, box_max]; the spec's margin, jitter and ceiling are not used.
CargoHold make_hold_in_box(HoldSpec spec, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max,
                           const std::vector<Eigen::Vector3d>& path);

struct RayHit {
  double range = std::numeric_limits<double>::infinity();  // along the unit direction [m]; inf: nothing
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();        // unit, facing the ray
  bool hit() const { return range < std::numeric_limits<double>::infinity(); }
};

// First surface met by the ray o + s d (d unit, s > 0). A ray starting
// outside the hold's inside, or inside a solid, meets nothing.
RayHit cast_ray(const CargoHold& hold, const Eigen::Vector3d& o, const Eigen::Vector3d& d);

}  // namespace hal::sim::laser
