#pragma once
// Renders what a downward camera sees of a textured floor plane (z = 0 in W):
// the simulated ground camera of the sequences and of the simulator.
//
// Exact geometry: every pixel centre (u, v) of the distorted image is mapped
// through the inverse of the radial-tangential model to its ray, the ray is
// intersected with the floor, and the floor texture is sampled there. So a
// floor point lands exactly at the pixel that pinhole + distortion predicts.
// The texture is mip-mapped and sampled trilinearly at the pixel's footprint,
// which keeps a far or oblique floor from aliasing.
//
// Sensor effects (all optional): exposure gain, vignetting, Gaussian noise,
// and motion blur (the average of several poses over the exposure).
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "hal/kit/camera_model.hpp"

namespace hal::sim::camera {

// The project's camera model (hal/kit): what is rendered is what the odometer undistorts.
using PinholeRadtan = hal::kit::CameraModel;

// Camera-frame point (z > 0) -> pixel.
Eigen::Vector2d project(const PinholeRadtan& c, const Eigen::Vector3d& p_cam);
// Pixel -> undistorted normalised coordinates (hal::kit::pixel_to_normalized;
// where it does not converge, its last iterate).
Eigen::Vector2d undistort_pixel(const PinholeRadtan& c, const Eigen::Vector2d& uv);

// A tiled (repeating) floor texture with its mip pyramid. Texel (i, j) covers
// floor x in [i, i+1) * metres_per_texel, y likewise; it repeats every tile.
class FloorTexture {
 public:
  // `grey` is 8-bit single channel; its sides are cut to powers of two.
  FloorTexture(const cv::Mat& grey, double metres_per_texel);
  // Grey level (0..255) at floor point (x, y) blurred over `footprint_m`.
  float sample(double x, double y, double footprint_m) const;
  double metres_per_texel() const { return texel_; }
  int levels() const { return static_cast<int>(mips_.size()); }
  // Mip level `level` (CV_32F, level 0 the cropped texture, each next one
  // pyrDown'd with wrap-around): for renderers that keep their own copy.
  const cv::Mat& mip(int level) const { return mips_.at(static_cast<std::size_t>(level)); }

 private:
  float bilinear(int level, double u, double v) const;
  std::vector<cv::Mat> mips_;  // CV_32F, level 0 full size
  double texel_;
};

// Textures made here (deterministic for a seed); the photographs come from files.
cv::Mat make_synthetic_texture(int size, std::uint64_t seed);   // blobs and strokes over multi-scale noise
cv::Mat make_low_texture(int size, std::uint64_t seed);         // almost uniform: +-3 grey levels, smooth
// Four mirrored copies: a seamless tile twice the size, less obviously periodic.
cv::Mat mirror_tile(const cv::Mat& grey);

struct SensorEffects {
  double gain = 1.0;           // exposure: multiplies the scene radiance
  double vignetting = 0.0;     // relative darkening in the image corners (0..1)
  double noise_sigma = 0.0;    // Gaussian read noise, grey levels
  std::uint64_t noise_seed = 1;
};

class FloorRenderer {
 public:
  FloorRenderer(const PinholeRadtan& camera, std::shared_ptr<const FloorTexture> texture);

  // Renders into `out` (CV_8UC1, width x height). Each T_WC in `exposure` is
  // one instant within the exposure (camera pose in W, OpenCV camera frame);
  // more than one gives motion blur. Pixels whose ray misses the floor are 0.
  void render(const std::vector<Eigen::Isometry3d>& exposure, const SensorEffects& effects, cv::Mat& out) const;

  const PinholeRadtan& camera() const { return cam_; }

 private:
  void render_radiance(const Eigen::Isometry3d& T_WC, cv::Mat& radiance) const;
  PinholeRadtan cam_;
  std::shared_ptr<const FloorTexture> tex_;
  std::vector<Eigen::Vector2d> rays_;  // undistorted normalised coordinates per pixel
  cv::Mat vignette_;                   // CV_32F, 1 - r^2/r_corner^2
};

}  // namespace hal::sim::camera
