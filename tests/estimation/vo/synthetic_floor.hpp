#pragma once
// Test helper: renders what a downward camera sees of a textured floor, with
// the camera model (distortion included) and a known body pose, so the
// odometer can be checked against exact motion. Host and Atom safe (no codecs).
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "estimation/vo/ground_plane_odometer.hpp"

namespace estimation::vo::testing {

struct BodyPose {
  double x = 0.0, y = 0.0, height = 1.0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
};

// A camera looking straight down from the body (image x = body -y,
// image y = body -x), a few centimetres off the body origin.
Eigen::Isometry3d downward_T_BS(const Eigen::Vector3d& offset = {0.05, 0.02, -0.08});
// A small test camera (376x240) with mild radial-tangential distortion.
CameraModel small_camera();
// The uEye-like 752x480 camera.
CameraModel full_camera();

// Multi-octave smoothed noise, 8-bit, deterministic for a seed.
cv::Mat procedural_texture(int size, std::uint64_t seed, double contrast = 1.0);

class FloorRenderer {
 public:
  // The texture covers [origin, origin + size * metres_per_texel] on the floor,
  // tiled beyond.
  FloorRenderer(const CameraModel& cam, const Eigen::Isometry3d& T_BS, cv::Mat texture,
                double metres_per_texel, Eigen::Vector2d origin = {-2.0, -2.0});
  // Renders into `out` (8-bit grey, reused).
  void render(const BodyPose& pose, cv::Mat& out);

 private:
  CameraModel cam_;
  Eigen::Isometry3d T_BS_;
  cv::Mat texture_;
  double res_;
  Eigen::Vector2d origin_;
  std::vector<Eigen::Vector3d> rays_S_;  // undistorted ray per pixel
  cv::Mat map_x_, map_y_;
};

}  // namespace estimation::vo::testing
