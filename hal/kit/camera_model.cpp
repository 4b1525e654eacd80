#include "hal/kit/camera_model.hpp"

#include <cmath>

#include <Eigen/LU>

namespace hal::kit {

Eigen::Vector2d distort_normalized(const CameraModel& cam, const Eigen::Vector2d& xn) {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + cam.k1 * r2 + cam.k2 * r2 * r2;
  return {x * radial + 2.0 * cam.p1 * x * y + cam.p2 * (r2 + 2.0 * x * x),
          y * radial + cam.p1 * (r2 + 2.0 * y * y) + 2.0 * cam.p2 * x * y};
}

namespace {
// Jacobian of distort_normalized at xn.
Eigen::Matrix2d distort_jacobian(const CameraModel& cam, const Eigen::Vector2d& xn) {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + cam.k1 * r2 + cam.k2 * r2 * r2;
  const double dradial_dr2 = cam.k1 + 2.0 * cam.k2 * r2;
  Eigen::Matrix2d j;
  j(0, 0) = radial + x * dradial_dr2 * 2.0 * x + 2.0 * cam.p1 * y + cam.p2 * 6.0 * x;
  j(0, 1) = x * dradial_dr2 * 2.0 * y + 2.0 * cam.p1 * x + cam.p2 * 2.0 * y;
  j(1, 0) = y * dradial_dr2 * 2.0 * x + cam.p1 * 2.0 * x + 2.0 * cam.p2 * y;
  j(1, 1) = radial + y * dradial_dr2 * 2.0 * y + cam.p1 * 6.0 * y + 2.0 * cam.p2 * x;
  return j;
}
}  // namespace

bool undistort_normalized(const CameraModel& cam, const Eigen::Vector2d& xd, Eigen::Vector2d& xn) {
  if (cam.k1 == 0.0 && cam.k2 == 0.0 && cam.p1 == 0.0 && cam.p2 == 0.0) {
    xn = xd;
    return true;
  }
  Eigen::Vector2d x = xd;  // the undistorted point is near the distorted one
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d err = distort_normalized(cam, x) - xd;
    if (err.squaredNorm() < 1e-26) break;
    const Eigen::Matrix2d j = distort_jacobian(cam, x);
    const double det = j.determinant();
    if (!(std::abs(det) > 1e-12)) return false;
    x -= j.inverse() * err;
    if (!x.allFinite()) return false;
  }
  xn = x;
  return (distort_normalized(cam, x) - xd).squaredNorm() < 1e-18;
}

bool pixel_to_normalized(const CameraModel& cam, const Eigen::Vector2d& px, Eigen::Vector2d& xn) {
  const Eigen::Vector2d xd((px.x() - cam.cu) / cam.fu, (px.y() - cam.cv) / cam.fv);
  return undistort_normalized(cam, xd, xn);
}

Eigen::Vector2d normalized_to_pixel(const CameraModel& cam, const Eigen::Vector2d& xn) {
  const Eigen::Vector2d xd = distort_normalized(cam, xn);
  return {cam.fu * xd.x() + cam.cu, cam.fv * xd.y() + cam.cv};
}

bool project(const CameraModel& cam, const Eigen::Vector3d& p_S, Eigen::Vector2d& px) {
  if (!(p_S.z() > 1e-9)) return false;
  px = normalized_to_pixel(cam, p_S.head<2>() / p_S.z());
  return px.allFinite();
}

bool is_valid(const CameraModel& cam) {
  const bool finite = std::isfinite(cam.fu) && std::isfinite(cam.fv) && std::isfinite(cam.cu) &&
                      std::isfinite(cam.cv) && std::isfinite(cam.k1) && std::isfinite(cam.k2) &&
                      std::isfinite(cam.p1) && std::isfinite(cam.p2);
  return finite && cam.fu > 0.0 && cam.fv > 0.0 && cam.width > 0 && cam.height > 0;
}

}  // namespace hal::kit
