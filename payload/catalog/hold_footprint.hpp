#pragma once
// What a picture shows of the hold: the floor, the four walls and the
// ceiling of an axis-aligned box (the geofence's box in the flight image,
// the simulated hold in the simulation), each a plane the camera's view can
// land on. A picture taken high or near a wall sees the wall as well as the
// floor; its footprint is then a polygon on each surface it meets.
//
// The view is the pyramid of the rays through the four corner pixels
// (floor_footprint.hpp's corners; the lens' bending of the edges between
// them is not followed), clipped by each face of the box; from inside a
// box every point of a face in that pyramid is in sight, so nothing hides
// another. The hold's structure (web frames, pillars, clutter) is not
// modelled: a frame standing out of a wall hides the wall behind it.
//
// Names and coordinates (W: x north, y west, z up, floor at z = min.z;
// firmware/vehicles/pelican.yaml, `reference:`), each surface's own 2-D
// coordinates in metres of W, so that its areas are true areas:
//   floor, ceiling     (x, y)
//   south  (x = min.x) (y, z)      north (x = max.x) (y, z)
//   east   (y = min.y) (x, z)      west  (y = max.y) (x, z)
// On a wall the first coordinate is where along it (W's x or y), the
// second the height above W's origin.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "payload/catalog/floor_footprint.hpp"

namespace payload::catalog {

struct HoldBox {
  Eigen::Vector3d min = Eigen::Vector3d(0, 0, 0);     // the floor's corner [m]
  Eigen::Vector3d max = Eigen::Vector3d(20, 15, 12);  // the opposite corner under the ceiling [m]
};

enum class Surface : std::uint8_t { floor, south, north, east, west, ceiling };
inline constexpr std::array<Surface, 6> kSurfaces{Surface::floor, Surface::south, Surface::north,
                                                  Surface::east,  Surface::west,  Surface::ceiling};
inline constexpr std::array<Surface, 4> kWalls{Surface::south, Surface::north, Surface::east, Surface::west};

const char* surface_name(Surface s);
std::optional<Surface> surface_from_name(std::string_view name);
bool is_wall(Surface s);
// The axis of W the surface's first coordinate runs along ("x" or "y"), and its second's ("y" or "z").
const char* first_axis(Surface s);
const char* second_axis(Surface s);

// True if the box has a positive extent along every axis and is finite.
bool is_valid(const HoldBox& hold);
// The point of W at a surface's coordinates, and back (the coordinates of a point's projection on it).
Eigen::Vector3d surface_point(const HoldBox& hold, Surface s, const Eigen::Vector2d& at);
Eigen::Vector2d surface_coordinates(Surface s, const Eigen::Vector3d& point_W);
// The face's rectangle in its coordinates: lower-left and upper-right corners.
std::array<Eigen::Vector2d, 2> surface_extent(const HoldBox& hold, Surface s);
// True if the coordinates lie on the face (its edges included).
bool on_surface(const HoldBox& hold, Surface s, const Eigen::Vector2d& at);
// True if the point is inside the box (its faces included).
bool inside(const HoldBox& hold, const Eigen::Vector3d& point_W);

// A picture's footprint on one surface: a convex polygon in the surface's
// coordinates, counter-clockwise in them, and its area [m^2].
struct SurfaceFootprint {
  Surface surface = Surface::floor;
  std::vector<Eigen::Vector2d> polygon;
  double area = 0.0;
};

// Every surface the picture taken from T_WB shows, in kSurfaces' order (a
// level picture low in the middle: the floor only; high near a corner: the
// floor and two walls). Empty when the camera is not inside the hold or the
// calibration cannot undistort a corner.
std::vector<SurfaceFootprint> hold_footprints(const DownCamera& camera, const Eigen::Isometry3d& T_WB,
                                              const HoldBox& hold);

// True if the picture taken from T_WB holds the point at `at` on surface s:
// the camera inside the hold and the point imaged (sees_point).
bool sees_surface_point(const DownCamera& camera, const Eigen::Isometry3d& T_WB, const HoldBox& hold, Surface s,
                        const Eigen::Vector2d& at);

}  // namespace payload::catalog
