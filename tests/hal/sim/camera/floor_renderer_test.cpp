#include <catch2/catch.hpp>
#include <cmath>

#include <opencv2/core.hpp>
#if defined(HAVE_OPENCV_CALIB3D)  // the host's OpenCV; the i686 one has no calib3d (toolchain/build-thirdparty)
#include <opencv2/calib3d.hpp>
#endif
#include <opencv2/imgproc.hpp>

#include "firmware/sim/sim_description.hpp"
#include "hal/sim/camera/floor_renderer.hpp"
#include "hal/sim/camera/sequence.hpp"

using namespace hal::sim::camera;

namespace {

// Camera looking down from `height`, tilted a little, OpenCV frame.
Eigen::Isometry3d downward(double x, double y, double height, double tilt_x, double tilt_y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d down;
  down << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // camera z = world -z
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * down *
               Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()).toRotationMatrix() *
               Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, height);
  return T;
}

#if defined(HAVE_OPENCV_CALIB3D)
// OpenCV's own projection: the independent reference for the renderer.
cv::Point2d cv_project(const PinholeRadtan& c, const Eigen::Isometry3d& T_WC, const Eigen::Vector3d& P) {
  const Eigen::Vector3d pc = T_WC.inverse() * P;
  std::vector<cv::Point3d> obj = {{pc.x(), pc.y(), pc.z()}};
  std::vector<cv::Point2d> img;
  const cv::Matx33d K(c.fu, 0, c.cu, 0, c.fv, c.cv, 0, 0, 1);
  const std::vector<double> dist = {c.k1, c.k2, c.p1, c.p2};
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, img);
  return img[0];
}

// The floor point seen at pixel `px`, via OpenCV's undistortion.
Eigen::Vector3d cv_floor_point(const PinholeRadtan& c, const Eigen::Isometry3d& T_WC, cv::Point2d px) {
  const cv::Matx33d K(c.fu, 0, c.cu, 0, c.fv, c.cv, 0, 0, 1);
  const std::vector<double> dist = {c.k1, c.k2, c.p1, c.p2};
  std::vector<cv::Point2d> in = {px}, out;
  cv::undistortPoints(in, out, K, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-14));
  const Eigen::Vector3d d = T_WC.linear() * Eigen::Vector3d(out[0].x, out[0].y, 1.0);
  const double lambda = -T_WC.translation().z() / d.z();
  return T_WC.translation() + lambda * d;
}
#else
// Without calib3d (the i686 tree) the reference is the camera model itself,
// project() and undistort_pixel(), which the host run of this file holds to
// OpenCV's projectPoints (1e-6 px) and which invert each other (1e-9 px) on
// both targets: the rendered-spot case below still proves the renderer
// against the distorted model here.
cv::Point2d cv_project(const PinholeRadtan& c, const Eigen::Isometry3d& T_WC, const Eigen::Vector3d& P) {
  const Eigen::Vector2d uv = project(c, T_WC.inverse() * P);
  return {uv.x(), uv.y()};
}

Eigen::Vector3d cv_floor_point(const PinholeRadtan& c, const Eigen::Isometry3d& T_WC, cv::Point2d px) {
  const Eigen::Vector2d xn = undistort_pixel(c, {px.x, px.y});
  const Eigen::Vector3d d = T_WC.linear() * Eigen::Vector3d(xn.x(), xn.y(), 1.0);
  const double lambda = -T_WC.translation().z() / d.z();
  return T_WC.translation() + lambda * d;
}
#endif

// Black floor with one Gaussian spot (sigma in texels) centred on floor point P.
cv::Mat spot_texture(int size, double texel, const Eigen::Vector3d& P, double sigma) {
  cv::Mat t(size, size, CV_8U, cv::Scalar(0));
  // Texel i covers [i, i+1) * texel, so its centre is at (i + 0.5) * texel.
  const double cx = P.x() / texel - 0.5, cy = P.y() / texel - 0.5;
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      const double di = std::remainder(i - cx, size), dj = std::remainder(j - cy, size);  // the texture repeats
      const double r2 = di * di + dj * dj;
      t.at<std::uint8_t>(j, i) = cv::saturate_cast<std::uint8_t>(250.0 * std::exp(-0.5 * r2 / (sigma * sigma)));
    }
  return t;
}

cv::Point2d centroid(const cv::Mat& img, cv::Point2d around, int half) {
  double sw = 0, sx = 0, sy = 0;
  for (int v = static_cast<int>(around.y) - half; v <= static_cast<int>(around.y) + half; ++v)
    for (int u = static_cast<int>(around.x) - half; u <= static_cast<int>(around.x) + half; ++u) {
      if (u < 0 || v < 0 || u >= img.cols || v >= img.rows) continue;
      const double w = img.at<std::uint8_t>(v, u);
      sw += w;
      sx += w * u;
      sy += w * v;
    }
  return {sx / sw, sy / sw};
}

double image_std(const cv::Mat& img) {
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  return sd[0];
}

}  // namespace

TEST_CASE("undistortion inverts the radial-tangential model over the whole image") {
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0);
  double worst = 0.0;
  for (int v = 0; v < c.height; v += 17)
    for (int u = 0; u < c.width; u += 17) {
      const Eigen::Vector2d xn = undistort_pixel(c, {u, v});
      const Eigen::Vector2d back = project(c, {xn.x(), xn.y(), 1.0});
      worst = std::max(worst, (back - Eigen::Vector2d(u, v)).norm());
    }
  CHECK(worst < 1e-9);
}

#if defined(HAVE_OPENCV_CALIB3D)
TEST_CASE("the renderer's projection agrees with OpenCV's projectPoints") {
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0);
  const Eigen::Isometry3d T = downward(0.3, -0.2, 1.4, 0.05, -0.03, 0.7);
  for (double x = -0.8; x <= 0.8; x += 0.4)
    for (double y = -0.6; y <= 0.6; y += 0.3) {
      const Eigen::Vector3d P(0.3 + x, -0.2 + y, 0.0);
      const Eigen::Vector2d mine = project(c, T.inverse() * P);
      const cv::Point2d ref = cv_project(c, T, P);
      CHECK(std::abs(mine.x() - ref.x) < 1e-6);
      CHECK(std::abs(mine.y() - ref.y) < 1e-6);
    }
}
#endif

TEST_CASE("a rendered floor point lands at the pixel the distorted camera model predicts") {
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0);
  const double texel = 0.005;  // a 5.12 m tile: one copy of the spot in view
  const Eigen::Isometry3d T = downward(1.0, 1.5, 1.0, 0.04, -0.06, 0.4);
  // Near the centre and near a corner, where the distortion moves points by tens of pixels.
  for (const cv::Point2d want : {cv::Point2d(390.3, 230.7), cv::Point2d(70.4, 60.2), cv::Point2d(690.6, 425.1)}) {
    const Eigen::Vector3d P = cv_floor_point(c, T, want);
    auto tex = std::make_shared<FloorTexture>(spot_texture(1024, texel, P, 2.0), texel);
    const FloorRenderer r(c, tex);
    cv::Mat img;
    r.render({T}, SensorEffects{}, img);
    const cv::Point2d ref = cv_project(c, T, P);
    const cv::Point2d got = centroid(img, ref, 12);
    INFO("pixel " << want << " OpenCV " << ref << " rendered " << got);
    CHECK(std::hypot(ref.x - want.x, ref.y - want.y) < 1e-6);
    CHECK(std::hypot(got.x - ref.x, got.y - ref.y) < 0.15);
    // Where a distortion-free pinhole would have put it: far away near the corners.
    const Eigen::Vector3d pc = T.inverse() * P;
    const cv::Point2d pinhole(c.fu * pc.x() / pc.z() + c.cu, c.fv * pc.y() / pc.z() + c.cv);
    if (want.x < 100 || want.x > 650) CHECK(std::hypot(pinhole.x - got.x, pinhole.y - got.y) > 20.0);
  }
}

TEST_CASE("mip-mapping keeps a fine texture from aliasing far away and sharp up close") {
  cv::Mat checker(256, 256, CV_8U);
  for (int j = 0; j < 256; ++j)
    for (int i = 0; i < 256; ++i) checker.at<std::uint8_t>(j, i) = ((i + j) % 2) != 0 ? 255 : 0;
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 0.5);
  auto tex = std::make_shared<FloorTexture>(checker, 0.0025);
  const FloorRenderer r(c, tex);
  cv::Mat far, near;
  // Far: a pixel covers about 6 texels; point sampling would give a salt-and-pepper image.
  r.render({downward(0, 0, 3.5, 0, 0, 0.3)}, SensorEffects{}, far);
  // Near: a pixel covers a fraction of a texel; the checker stays (bilinear
  // interpolation of a one-texel checker has a standard deviation of 127.5 / 3).
  r.render({downward(0, 0, 0.15, 0, 0, 0.3)}, SensorEffects{}, near);
  CHECK(image_std(checker) > 120.0);
  CHECK(image_std(far) < 12.0);
  CHECK(image_std(near) > 38.0);
}

TEST_CASE("sensor effects: gain, vignetting and noise as specified") {
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 0.5);
  auto tex = std::make_shared<FloorTexture>(cv::Mat(64, 64, CV_8U, cv::Scalar(100)), 0.01);
  const FloorRenderer r(c, tex);
  const auto T = downward(0, 0, 1.2, 0, 0, 0);
  cv::Mat img;
  SensorEffects fx;
  fx.gain = 1.5;
  r.render({T}, fx, img);
  CHECK(img.at<std::uint8_t>(120, 188) == 150);
  fx = SensorEffects{};
  fx.vignetting = 0.3;
  r.render({T}, fx, img);
  const double centre = img.at<std::uint8_t>(static_cast<int>(std::lround(c.cv)), static_cast<int>(std::lround(c.cu)));
  CHECK(centre == Approx(100).margin(0.6));
  // The corner farthest from the principal point is darkened by the full 30 %.
  const int fu = c.cu > c.width / 2.0 ? 0 : c.width - 1;
  const int fv = c.cv > c.height / 2.0 ? 0 : c.height - 1;
  CHECK(img.at<std::uint8_t>(fv, fu) == Approx(70).margin(1.0));
  fx = SensorEffects{};
  fx.noise_sigma = 3.0;
  fx.noise_seed = 5;
  r.render({T}, fx, img);
  CHECK(image_std(img) == Approx(3.0).margin(0.15));
  cv::Mat again;
  r.render({T}, fx, again);
  CHECK(cv::norm(img, again, cv::NORM_INF) == 0.0);  // deterministic for a seed
  fx.noise_seed = 6;
  r.render({T}, fx, again);
  CHECK(cv::norm(img, again, cv::NORM_INF) > 0.0);
}

TEST_CASE("motion blur averages the poses over the exposure") {
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 0.5);
  auto tex = std::make_shared<FloorTexture>(make_synthetic_texture(512, 3), 0.0025);
  const FloorRenderer r(c, tex);
  cv::Mat sharp, blurred;
  r.render({downward(0, 0, 1.2, 0, 0, 0)}, SensorEffects{}, sharp);
  std::vector<Eigen::Isometry3d> sweep;
  for (int i = 0; i < 5; ++i) sweep.push_back(downward(0.01 * i, 0, 1.2, 0, 0, 0));  // 4 cm in the exposure
  r.render(sweep, SensorEffects{}, blurred);
  auto gradient_energy = [](const cv::Mat& m, bool along_x) {
    cv::Mat g;
    cv::Sobel(m, g, CV_32F, along_x ? 1 : 0, along_x ? 0 : 1);
    return cv::norm(g);
  };
  // Blur along world x (image x for this pose) removes gradient along x much more than along y.
  const double ex = gradient_energy(blurred, true) / gradient_energy(sharp, true);
  const double ey = gradient_energy(blurred, false) / gradient_energy(sharp, false);
  CHECK(ex < 0.7);
  CHECK(ey > ex + 0.1);
}

TEST_CASE("the low-texture floor has almost no intensity structure, the synthetic one plenty") {
  const cv::Mat low = make_low_texture(256, 1), rich = make_synthetic_texture(256, 1);
  CHECK(image_std(low) < 3.0);
  CHECK(image_std(rich) > 25.0);
  CHECK(cv::norm(make_synthetic_texture(256, 1), rich, cv::NORM_INF) == 0.0);
}
