#include "payload/catalog/hold_footprint.hpp"

#include <algorithm>
#include <cmath>

namespace payload::catalog {

const char* surface_name(Surface s) {
  switch (s) {
    case Surface::floor: return "floor";
    case Surface::south: return "south";
    case Surface::north: return "north";
    case Surface::east: return "east";
    case Surface::west: return "west";
    case Surface::ceiling: return "ceiling";
  }
  return "?";
}

std::optional<Surface> surface_from_name(std::string_view name) {
  for (const Surface s : kSurfaces) {
    if (name == surface_name(s)) return s;
  }
  return std::nullopt;
}

bool is_wall(Surface s) { return s != Surface::floor && s != Surface::ceiling; }

const char* first_axis(Surface s) { return s == Surface::south || s == Surface::north ? "y" : "x"; }
const char* second_axis(Surface s) { return is_wall(s) ? "z" : "y"; }

bool is_valid(const HoldBox& h) {
  return h.min.allFinite() && h.max.allFinite() && (h.max - h.min).minCoeff() > 0.0;
}

Eigen::Vector3d surface_point(const HoldBox& h, Surface s, const Eigen::Vector2d& a) {
  switch (s) {
    case Surface::floor: return {a.x(), a.y(), h.min.z()};
    case Surface::ceiling: return {a.x(), a.y(), h.max.z()};
    case Surface::south: return {h.min.x(), a.x(), a.y()};
    case Surface::north: return {h.max.x(), a.x(), a.y()};
    case Surface::east: return {a.x(), h.min.y(), a.y()};
    case Surface::west: return {a.x(), h.max.y(), a.y()};
  }
  return {a.x(), a.y(), h.min.z()};
}

Eigen::Vector2d surface_coordinates(Surface s, const Eigen::Vector3d& p) {
  switch (s) {
    case Surface::floor:
    case Surface::ceiling: return {p.x(), p.y()};
    case Surface::south:
    case Surface::north: return {p.y(), p.z()};
    case Surface::east:
    case Surface::west: return {p.x(), p.z()};
  }
  return {p.x(), p.y()};
}

std::array<Eigen::Vector2d, 2> surface_extent(const HoldBox& h, Surface s) {
  return {surface_coordinates(s, h.min), surface_coordinates(s, h.max)};
}

bool on_surface(const HoldBox& h, Surface s, const Eigen::Vector2d& a) {
  const auto [lo, hi] = surface_extent(h, s);
  return a.allFinite() && a.x() >= lo.x() && a.x() <= hi.x() && a.y() >= lo.y() && a.y() <= hi.y();
}

bool inside(const HoldBox& h, const Eigen::Vector3d& p) {
  return p.allFinite() && (p - h.min).minCoeff() >= 0.0 && (h.max - p).minCoeff() >= 0.0;
}

namespace {

// Keeps the part of a planar polygon (in W) where n . (p - o) >= 0 (Sutherland-Hodgman, one plane).
std::vector<Eigen::Vector3d> clip(const std::vector<Eigen::Vector3d>& poly, const Eigen::Vector3d& n,
                                  const Eigen::Vector3d& o) {
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& p = poly[i];
    const Eigen::Vector3d& q = poly[(i + 1) % poly.size()];
    const double sp = n.dot(p - o), sq = n.dot(q - o);
    if (sp >= 0) kept.push_back(p);
    if ((sp >= 0) != (sq >= 0)) kept.push_back(p + (sp / (sp - sq)) * (q - p));
  }
  return kept;
}

}  // namespace

std::vector<SurfaceFootprint> hold_footprints(const DownCamera& camera, const Eigen::Isometry3d& T_WB,
                                              const HoldBox& hold) {
  std::vector<SurfaceFootprint> out;
  if (!is_valid(hold)) return out;
  std::array<Eigen::Vector3d, 4> rays;
  Eigen::Vector3d o;
  if (!corner_rays(camera, T_WB, rays, o) || !inside(hold, o)) return out;
  // The pyramid's four sides, each through the camera and two neighbouring corner rays, facing in.
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  for (const auto& r : rays) middle += r.normalized();
  std::array<Eigen::Vector3d, 4> sides;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    sides[i] = rays[i].cross(rays[(i + 1) % rays.size()]);
    if (sides[i].dot(middle) < 0) sides[i] = -sides[i];
  }
  for (const Surface s : kSurfaces) {
    const auto [lo, hi] = surface_extent(hold, s);
    std::vector<Eigen::Vector3d> poly{surface_point(hold, s, lo), surface_point(hold, s, {hi.x(), lo.y()}),
                                      surface_point(hold, s, hi), surface_point(hold, s, {lo.x(), hi.y()})};
    for (const auto& n : sides) {
      if (poly.size() < 3) break;
      poly = clip(poly, n, o);
    }
    if (poly.size() < 3) continue;
    SurfaceFootprint f;
    f.surface = s;
    for (const auto& p : poly) f.polygon.push_back(surface_coordinates(s, p));
    const double a = polygon_signed_area(f.polygon);
    if (a < 0) std::reverse(f.polygon.begin(), f.polygon.end());
    f.area = std::abs(a);
    if (!(f.area > 1e-9)) continue;  // grazed along an edge: no picture of it
    out.push_back(std::move(f));
  }
  return out;
}

bool sees_surface_point(const DownCamera& camera, const Eigen::Isometry3d& T_WB, const HoldBox& hold, Surface s,
                        const Eigen::Vector2d& at) {
  if (!is_valid(hold) || !on_surface(hold, s, at)) return false;
  const Eigen::Vector3d camera_W = (T_WB * camera.T_BS).translation();
  if (!inside(hold, camera_W)) return false;
  return sees_point(camera, T_WB, surface_point(hold, s, at));
}

}  // namespace payload::catalog
