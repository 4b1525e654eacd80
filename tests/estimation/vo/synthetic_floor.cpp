#include "tests/estimation/vo/synthetic_floor.hpp"

#include <cmath>
#include <algorithm>
#include <cstddef>

#include <opencv2/imgproc.hpp>

#include "hal/kit/camera_model.hpp"
#include "estimation/vo/floor_geometry.hpp"

namespace estimation::vo::testing {

Eigen::Isometry3d downward_T_BS(const Eigen::Vector3d& offset) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0.0, -1.0, 0.0);
  R.col(1) = Eigen::Vector3d(-1.0, 0.0, 0.0);
  R.col(2) = Eigen::Vector3d(0.0, 0.0, -1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = offset;
  return T;
}

CameraModel small_camera() {
  CameraModel c;
  c.fu = 230.0;
  c.fv = 231.0;
  c.cu = 187.0;
  c.cv = 121.0;
  c.k1 = -0.08;
  c.k2 = 0.02;
  c.p1 = 0.0008;
  c.p2 = -0.0005;
  c.width = 376;
  c.height = 240;
  return c;
}

CameraModel full_camera() {
  CameraModel c;
  c.fu = 460.0;
  c.fv = 459.0;
  c.cu = 375.0;
  c.cv = 241.0;
  c.k1 = -0.28;
  c.k2 = 0.07;
  c.p1 = 0.0002;
  c.p2 = 0.00002;
  c.width = 752;
  c.height = 480;
  return c;
}

namespace {
// Plain loops (not cv::meanStdDev), the same on every target.
void mean_stddev(const cv::Mat& m, double& mean, double& stddev) {
  double sum = 0.0, sum2 = 0.0;
  for (int y = 0; y < m.rows; ++y) {
    const float* row = m.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x) {
      const double v = static_cast<double>(row[x]);
      sum += v;
      sum2 += v * v;
    }
  }
  const double n = static_cast<double>(m.total());
  mean = sum / n;
  stddev = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}
}  // namespace

cv::Mat procedural_texture(int size, std::uint64_t seed, double contrast) {
  cv::RNG rng(seed);
  cv::Mat acc(size, size, CV_32F, cv::Scalar(0));
  cv::Mat noise(size, size, CV_32F);
  // Octaves of blurred noise: blobs of several sizes, like gravel or concrete.
  const double sigmas[] = {1.0, 2.5, 6.0, 15.0};
  const double weights[] = {0.6, 1.0, 1.2, 1.0};
  for (int o = 0; o < 4; ++o) {
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::Mat blurred;
    cv::GaussianBlur(noise, blurred, cv::Size(0, 0), sigmas[o], sigmas[o], cv::BORDER_REFLECT);
    double mean = 0.0, stddev = 0.0;
    mean_stddev(blurred, mean, stddev);
    acc += blurred * (weights[o] / (stddev + 1e-9));
  }
  double mean = 0.0, stddev = 0.0;
  mean_stddev(acc, mean, stddev);
  cv::Mat out;
  acc.convertTo(out, CV_8U, 40.0 * contrast / stddev, 128.0 - 40.0 * contrast * mean / stddev);
  return out;
}

FloorRenderer::FloorRenderer(const CameraModel& cam, const Eigen::Isometry3d& T_BS,
                             cv::Mat texture, double metres_per_texel, Eigen::Vector2d origin)
    : cam_(cam), T_BS_(T_BS), texture_(std::move(texture)), res_(metres_per_texel), origin_(origin) {
  rays_S_.resize(static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height));
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      Eigen::Vector2d xn;
      if (!pixel_to_normalized(cam, {static_cast<double>(u), static_cast<double>(v)}, xn))
        xn = Eigen::Vector2d(1e3, 1e3);
      rays_S_[static_cast<std::size_t>(v) * static_cast<std::size_t>(cam.width) + static_cast<std::size_t>(u)] =
          Eigen::Vector3d(xn.x(), xn.y(), 1.0);
    }
  map_x_.create(cam.height, cam.width, CV_32F);
  map_y_.create(cam.height, cam.width, CV_32F);
}

void FloorRenderer::render(const BodyPose& p, cv::Mat& out) {
  const Eigen::Matrix3d R_WB = rotation_rpy(p.roll, p.pitch, p.yaw);
  const Eigen::Matrix3d R_WS = R_WB * T_BS_.linear();
  const Eigen::Vector3d c = Eigen::Vector3d(p.x, p.y, p.height) + R_WB * T_BS_.translation();
  const double inv = 1.0 / res_;
  const double tw = static_cast<double>(texture_.cols), th = static_cast<double>(texture_.rows);
  for (int v = 0; v < cam_.height; ++v) {
    float* mx = map_x_.ptr<float>(v);
    float* my = map_y_.ptr<float>(v);
    for (int u = 0; u < cam_.width; ++u) {
      const Eigen::Vector3d d =
          R_WS * rays_S_[static_cast<std::size_t>(v) * static_cast<std::size_t>(cam_.width) + static_cast<std::size_t>(u)];
      double tx = -1.0, ty = -1.0;
      if (d.z() < -1e-9) {
        const double lambda = -c.z() / d.z();
        // Texture coordinates, wrapped so the floor tiles without end.
        tx = std::fmod((c.x() + lambda * d.x() - origin_.x()) * inv, tw);
        ty = std::fmod((c.y() + lambda * d.y() - origin_.y()) * inv, th);
        if (tx < 0.0) tx += tw;
        if (ty < 0.0) ty += th;
      }
      mx[u] = static_cast<float>(tx);
      my[u] = static_cast<float>(ty);
    }
  }
  cv::remap(texture_, out, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_WRAP);
}

}  // namespace estimation::vo::testing
