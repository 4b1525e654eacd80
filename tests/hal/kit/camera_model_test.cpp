#include <catch2/catch.hpp>

#include <algorithm>

#include "hal/kit/camera_model.hpp"

using namespace hal::kit;

namespace {
// A wide lens (k1 = -0.28) at 752x480, like the EuRoC MT9V034.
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
}  // namespace

TEST_CASE("Distortion of a point follows the plumb-bob formula worked by hand") {
  CameraModel c;
  c.fu = c.fv = 100.0;
  c.k1 = 0.1;
  c.k2 = 0.01;
  c.p1 = 0.001;
  c.p2 = 0.002;
  // x = 0.5, y = 0.2: r2 = 0.29, radial = 1 + 0.029 + 0.000841 = 1.029841
  // xd = 0.5*1.029841 + 2*0.001*0.1 + 0.002*(0.29 + 0.5) = 0.5149205 + 0.0002 + 0.00158
  // yd = 0.2*1.029841 + 0.001*(0.29 + 0.08) + 2*0.002*0.1 = 0.2059682 + 0.00037 + 0.0004
  const Eigen::Vector2d d = distort_normalized(c, {0.5, 0.2});
  CHECK(d.x() == Approx(0.5167005).epsilon(1e-12));
  CHECK(d.y() == Approx(0.2067382).epsilon(1e-12));
}

TEST_CASE("Undistortion inverts distortion over the whole image of a strongly distorted lens") {
  const CameraModel c = full_camera();  // k1 = -0.28: a wide lens
  double worst = 0.0;
  for (int v = 0; v < c.height; v += 16)
    for (int u = 0; u < c.width; u += 16) {
      const Eigen::Vector2d px(u, v);
      Eigen::Vector2d xn;
      REQUIRE(pixel_to_normalized(c, px, xn));
      const Eigen::Vector2d back = normalized_to_pixel(c, xn);
      worst = std::max(worst, (back - px).norm());
    }
  CHECK(worst < 1e-9);
}

TEST_CASE("Undistortion without distortion is the pinhole inverse") {
  CameraModel c = small_camera();
  c.k1 = c.k2 = c.p1 = c.p2 = 0.0;
  Eigen::Vector2d xn;
  REQUIRE(pixel_to_normalized(c, {c.cu + 23.0, c.cv - 46.2}, xn));
  CHECK(xn.x() == Approx(23.0 / c.fu));
  CHECK(xn.y() == Approx(-46.2 / c.fv));
}

TEST_CASE("Projection of a camera-frame point matches the pinhole by hand and rejects points behind") {
  CameraModel c;
  c.fu = 400.0;
  c.fv = 420.0;
  c.cu = 320.0;
  c.cv = 240.0;
  c.width = 640;
  c.height = 480;
  Eigen::Vector2d px;
  REQUIRE(project(c, {0.2, -0.1, 2.0}, px));
  CHECK(px.x() == Approx(320.0 + 400.0 * 0.1));
  CHECK(px.y() == Approx(240.0 - 420.0 * 0.05));
  CHECK_FALSE(project(c, {0.2, -0.1, -2.0}, px));
}

TEST_CASE("A camera model without focal length or size is rejected") {
  CameraModel c = small_camera();
  CHECK(is_valid(c));
  c.fu = 0.0;
  CHECK_FALSE(is_valid(c));
  c = small_camera();
  c.width = 0;
  CHECK_FALSE(is_valid(c));
}
