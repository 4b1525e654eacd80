#include "payload/catalog/floor_footprint.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace payload::catalog {
namespace {

std::array<Eigen::Vector2d, 4> corner_pixels(const hal::kit::CameraModel& m) {
  // The outer edges of the corner pixels ((0, 0) is the top-left pixel's centre).
  const double u1 = m.width - 0.5, v1 = m.height - 0.5;
  return {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(u1, -0.5), Eigen::Vector2d(u1, v1), Eigen::Vector2d(-0.5, v1)};
}

}  // namespace

Eigen::Isometry3d body_pose(const CaptureRecord& r) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(r.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(r.pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(r.roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = r.position;
  return T;
}

bool sees_floor_point(const DownCamera& camera, const Eigen::Isometry3d& T_WB, const Eigen::Vector2d& floor_point) {
  return sees_point(camera, T_WB, Eigen::Vector3d(floor_point.x(), floor_point.y(), 0.0));
}

bool sees_point(const DownCamera& camera, const Eigen::Isometry3d& T_WB, const Eigen::Vector3d& point_W) {
  const hal::kit::CameraModel& m = camera.model;
  if (!hal::kit::is_valid(m) || !point_W.allFinite()) return false;
  const Eigen::Isometry3d T_WS = T_WB * camera.T_BS;
  const Eigen::Vector3d p_S = T_WS.inverse() * point_W;
  if (!(p_S.z() > 1e-9)) return false;
  const Eigen::Vector2d xn = p_S.head<2>() / p_S.z();
  // The widest undistorted ray the picture holds: its corners'.
  double max_r = 0.0;
  for (const Eigen::Vector2d& px : corner_pixels(m)) {
    Eigen::Vector2d c;
    if (!hal::kit::pixel_to_normalized(m, px, c)) return false;
    max_r = std::max(max_r, c.norm());
  }
  if (xn.norm() > max_r) return false;
  const Eigen::Vector2d px = hal::kit::normalized_to_pixel(m, xn);
  return px.allFinite() && px.x() >= -0.5 && px.x() < m.width - 0.5 && px.y() >= -0.5 && px.y() < m.height - 0.5;
}

bool floor_footprint(const DownCamera& camera, const Eigen::Isometry3d& T_WB, std::array<Eigen::Vector2d, 4>& corners) {
  std::array<Eigen::Vector3d, 4> rays_W;
  Eigen::Vector3d o;
  if (!corner_rays(camera, T_WB, rays_W, o) || !(o.z() > 0.0)) return false;
  for (std::size_t i = 0; i < rays_W.size(); ++i) {
    if (!(rays_W[i].z() < -1e-9)) return false;
    corners[i] = (o - o.z() / rays_W[i].z() * rays_W[i]).head<2>();
  }
  return true;
}

bool corner_rays(const DownCamera& camera, const Eigen::Isometry3d& T_WB, std::array<Eigen::Vector3d, 4>& rays_W,
                 Eigen::Vector3d& centre_W) {
  const hal::kit::CameraModel& m = camera.model;
  if (!hal::kit::is_valid(m)) return false;
  const Eigen::Isometry3d T_WS = T_WB * camera.T_BS;
  const auto pixels = corner_pixels(m);
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    Eigen::Vector2d xn;
    if (!hal::kit::pixel_to_normalized(m, pixels[i], xn)) return false;
    rays_W[i] = T_WS.linear() * Eigen::Vector3d(xn.x(), xn.y(), 1.0);
  }
  centre_W = T_WS.translation();
  return true;
}

bool centre_floor_point(const DownCamera& camera, const Eigen::Isometry3d& T_WB, Eigen::Vector2d& point) {
  const Eigen::Isometry3d T_WS = T_WB * camera.T_BS;
  const Eigen::Vector3d ray_W = T_WS.linear() * Eigen::Vector3d::UnitZ();  // the principal point: xn = (0, 0)
  const Eigen::Vector3d o = T_WS.translation();
  if (!(ray_W.z() < -1e-9) || !(o.z() > 0.0)) return false;
  point = (o - o.z() / ray_W.z() * ray_W).head<2>();
  return true;
}

namespace {

double signed_area(const std::vector<Eigen::Vector2d>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

double polygon_area(const std::array<Eigen::Vector2d, 4>& corners) {
  return std::abs(signed_area(std::vector<Eigen::Vector2d>(corners.begin(), corners.end())));
}

double polygon_area(const std::vector<Eigen::Vector2d>& corners) { return std::abs(signed_area(corners)); }

double polygon_signed_area(const std::vector<Eigen::Vector2d>& corners) { return signed_area(corners); }

std::vector<Eigen::Vector2d> intersection(const std::array<Eigen::Vector2d, 4>& a, const std::array<Eigen::Vector2d, 4>& b) {
  return intersection(std::vector<Eigen::Vector2d>(a.begin(), a.end()), std::vector<Eigen::Vector2d>(b.begin(), b.end()));
}

std::vector<Eigen::Vector2d> intersection(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  std::vector<Eigen::Vector2d> subject = a;
  std::vector<Eigen::Vector2d> clip = b;
  if (clip.size() < 3) return {};
  if (signed_area(clip) < 0) std::reverse(clip.begin(), clip.end());  // counter-clockwise: inside is on the left
  for (std::size_t e = 0; e < clip.size() && !subject.empty(); ++e) {
    const Eigen::Vector2d& c0 = clip[e];
    const Eigen::Vector2d edge = clip[(e + 1) % clip.size()] - c0;
    std::vector<Eigen::Vector2d> kept;
    for (std::size_t i = 0; i < subject.size(); ++i) {
      const Eigen::Vector2d& p = subject[i];
      const Eigen::Vector2d& q = subject[(i + 1) % subject.size()];
      const double sp = cross(edge, p - c0), sq = cross(edge, q - c0);
      if (sp >= 0) kept.push_back(p);
      if ((sp >= 0) != (sq >= 0)) kept.push_back(p + (sp / (sp - sq)) * (q - p));
    }
    subject = std::move(kept);
  }
  if (subject.size() < 3) subject.clear();
  return subject;
}

double overlap_area(const std::array<Eigen::Vector2d, 4>& a, const std::array<Eigen::Vector2d, 4>& b) {
  const std::vector<Eigen::Vector2d> common = intersection(a, b);
  return common.empty() ? 0.0 : std::abs(signed_area(common));
}

double overlap_area(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  const std::vector<Eigen::Vector2d> common = intersection(a, b);
  return common.empty() ? 0.0 : std::abs(signed_area(common));
}

}  // namespace payload::catalog
