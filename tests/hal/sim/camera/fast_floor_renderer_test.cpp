// The fast floor renderer against the exact one, and against geometry worked
// out by hand: the floor point under the principal point, a yaw that turns
// the image, a height that scales it; its sensor effects and its refusals.
#include "firmware/sim/sim_description.hpp"
#include "hal/sim/camera/fast_floor_renderer.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include <opencv2/core.hpp>

#include "hal/sim/camera/sequence.hpp"

using namespace hal::sim::camera;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Camera looking down from `height`, tilted, OpenCV frame (as floor_renderer_test).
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

cv::Mat render_fast(FastFloorRenderer& r, const Eigen::Isometry3d& T, const SensorEffects& fx = {}) {
  cv::Mat img(r.camera().height, r.camera().width, CV_8U, cv::Scalar(77));
  REQUIRE(r.render(T, fx, {img.data, img.total()}, img.step));
  return img;
}

// A square distortion-free camera with its principal point on the centre pixel.
PinholeRadtan square_camera(int side, double f) {
  PinholeRadtan c;
  c.width = c.height = side;
  c.fu = c.fv = f;
  c.cu = c.cv = (side - 1) / 2.0;
  return c;
}

struct Agreement {
  double within_one = 0.0;  // fraction of pixels that differ by at most one grey level
  int worst = 0;
  double mean_abs = 0.0;
};

Agreement compare(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  Agreement g;
  g.within_one = static_cast<double>(cv::countNonZero(d <= 1)) / static_cast<double>(d.total());
  double mx = 0.0;
  cv::minMaxLoc(d, nullptr, &mx);
  g.worst = static_cast<int>(mx);
  g.mean_abs = cv::mean(d)[0];
  return g;
}

}  // namespace

// Not zero, because the fast renderer works in float where the exact one
// works in double: the floor point (relative to the camera reduced into one
// tile), the footprint and the log2 behind the mip blend differ by about
// 1e-4 of a texel or a level, which moves a grey level by a few thousandths;
// a pixel whose exact value lies that close to a rounding boundary comes out
// one level off. Nothing else differs: the same rays, the same mip pyramid,
// the same footprint rule, the same trilinear blend.
TEST_CASE("the fast renderer agrees with the exact one to a grey level on the same pose, camera and texture") {
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0);
  auto tex = std::make_shared<FloorTexture>(mirror_tile(make_synthetic_texture(512, 5)), 0.0025);
  const FloorRenderer exact(c, tex);
  FastFloorRenderer fast(c, tex);
  struct Case {
    const char* name;
    Eigen::Isometry3d T;
  };
  const Case cases[] = {
      {"level at 1.5 m", downward(0.4, -0.3, 1.5, 0.0, 0.0, 0.7)},
      {"low, 0.4 m (mostly level 0)", downward(-1.2, 2.1, 0.4, 0.02, -0.03, -2.0)},
      {"tilted 0.25 rad at 1.2 m", downward(3.3, 1.0, 1.2, 0.25, -0.1, 2.5)},
      {"high, 4 m (levels 2-3)", downward(12.7, -8.1, 4.0, -0.05, 0.04, 1.1)},
      {"far from the origin (40 m)", downward(40.3, -37.9, 1.6, 0.03, 0.0, -0.4)},
  };
  for (const Case& k : cases) {
    cv::Mat want;
    exact.render({k.T}, SensorEffects{}, want);
    const cv::Mat got = render_fast(fast, k.T);
    const Agreement g = compare(want, got);
    const int off = cv::countNonZero(want != got);
    INFO(k.name << ": " << off << " of " << want.total() << " pixels differ, worst by " << g.worst);
    CHECK(g.worst <= 1);
    CHECK(g.within_one == 1.0);
    CHECK(off < 0.001 * static_cast<double>(want.total()));  // under 0.1 %: 361 pixels
  }
  // With gain and vignetting too (no noise: the generators differ by design).
  SensorEffects fx;
  fx.gain = 1.3;
  fx.vignetting = 0.25;
  const auto T = downward(0.4, -0.3, 1.5, 0.05, 0.02, 0.7);
  cv::Mat want;
  exact.render({T}, fx, want);
  const Agreement g = compare(want, render_fast(fast, T, fx));
  INFO("gain and vignetting: mean |diff| " << g.mean_abs << ", worst " << g.worst);
  CHECK(g.worst <= 1);
  CHECK(g.mean_abs < 0.001);
}

TEST_CASE("the principal point's pixel shows the floor texel straight under the camera") {
  // Default distortion, principal point on a pixel centre: its ray is the
  // optical axis whatever the distortion.
  PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0);
  c.cu = 367.0;
  c.cv = 248.0;
  cv::Mat grey(64, 64, CV_8U);
  cv::randu(grey, 0, 256);
  const double texel = 0.0025;
  auto tex = std::make_shared<FloorTexture>(grey, texel);
  FastFloorRenderer fast(c, tex);
  // At 1 m a pixel covers 2.2 mm < a texel: level 0, plain bilinear, exact at a texel centre.
  const double tile = 64 * texel;
  for (const auto& [i, j, tiles_x, tiles_y] :
       {std::tuple{5, 9, 0, 0}, std::tuple{63, 0, 3, -2}, std::tuple{31, 47, -7, 11}, std::tuple{0, 63, 20, 20}}) {
    const double x = (i + 0.5) * texel + tiles_x * tile, y = (j + 0.5) * texel + tiles_y * tile;
    const cv::Mat img = render_fast(fast, downward(x, y, 1.0, 0.0, 0.0, 0.3));
    INFO("texel (" << i << ", " << j << ") in tile (" << tiles_x << ", " << tiles_y << ")");
    CHECK(img.at<std::uint8_t>(248, 367) == grey.at<std::uint8_t>(j, i));
  }
}

TEST_CASE("a quarter turn of yaw turns the image a quarter turn") {
  const PinholeRadtan c = square_camera(241, 300.0);
  auto tex = std::make_shared<FloorTexture>(make_synthetic_texture(512, 2), 0.0025);
  FastFloorRenderer fast(c, tex);
  const cv::Mat a = render_fast(fast, downward(0.3, 0.2, 1.1, 0.0, 0.0, 0.4));
  const cv::Mat b = render_fast(fast, downward(0.3, 0.2, 1.1, 0.0, 0.0, 0.4 + kPi / 2));
  // Pixel offset (x, y) from the centre sees the floor at yaw + (x, -y) h / f, so
  // with the yaw a quarter turn on, pixel (x, y) sees what (y, -x) saw.
  const int m = 120;
  int off = 0;
  double sum = 0.0;
  for (int r = 0; r < c.height; ++r)
    for (int col = 0; col < c.width; ++col) {
      const int x = col - m, y = r - m;
      const int d = std::abs(b.at<std::uint8_t>(r, col) - a.at<std::uint8_t>(m - x, m + y));
      off += d > 1 ? 1 : 0;
      sum += d;
    }
  CHECK(off == 0);
  CHECK(sum / static_cast<double>(c.width * c.height) < 0.05);
  // And it is not the same picture turned back (the test can fail).
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  CHECK(cv::mean(diff)[0] > 10.0);
}

TEST_CASE("twice the height shows the same floor at half the pixel offsets") {
  const PinholeRadtan c = square_camera(241, 300.0);
  auto tex = std::make_shared<FloorTexture>(make_synthetic_texture(512, 4), 0.008);
  FastFloorRenderer fast(c, tex);
  // Footprints 0.8 / 300 = 2.7 mm and 5.3 mm, both under a texel: level 0 at both heights.
  const cv::Mat low = render_fast(fast, downward(0.5, 0.5, 0.8, 0.0, 0.0, 0.0));
  const cv::Mat high = render_fast(fast, downward(0.5, 0.5, 1.6, 0.0, 0.0, 0.0));
  const int m = 120;
  int off = 0, compared = 0;
  for (int dy = -60; dy <= 60; ++dy)
    for (int dx = -60; dx <= 60; ++dx) {
      const int d = std::abs(high.at<std::uint8_t>(m + dy, m + dx) - low.at<std::uint8_t>(m + 2 * dy, m + 2 * dx));
      off += d > 1 ? 1 : 0;
      ++compared;
    }
  CHECK(off == 0);
  CHECK(compared == 121 * 121);
  // The same offsets unscaled do not match: the scale is what makes them agree.
  double unscaled = 0.0;
  for (int dy = -60; dy <= 60; ++dy)
    for (int dx = -60; dx <= 60; ++dx)
      unscaled += std::abs(high.at<std::uint8_t>(m + dy, m + dx) - low.at<std::uint8_t>(m + dy, m + dx));
  CHECK(unscaled / compared > 5.0);
}

TEST_CASE("the fast renderer's mip blend keeps a fine checker from aliasing far away and sharp up close") {
  cv::Mat checker(256, 256, CV_8U);
  for (int j = 0; j < 256; ++j)
    for (int i = 0; i < 256; ++i) checker.at<std::uint8_t>(j, i) = ((i + j) % 2) != 0 ? 255 : 0;
  auto tex = std::make_shared<FloorTexture>(checker, 0.0025);
  FastFloorRenderer fast(scaled_camera(firmware::builtin_vehicle().camera.calibration, 0.5), tex);
  auto sd = [](const cv::Mat& m) {
    cv::Scalar mean, s;
    cv::meanStdDev(m, mean, s);
    return s[0];
  };
  CHECK(sd(render_fast(fast, downward(0, 0, 3.5, 0, 0, 0.3))) < 12.0);
  CHECK(sd(render_fast(fast, downward(0, 0, 0.15, 0, 0, 0.3))) > 38.0);
}

TEST_CASE("the fast renderer's noise has the asked sigma and is the same bytes for the same seed") {
  auto tex = std::make_shared<FloorTexture>(cv::Mat(64, 64, CV_8U, cv::Scalar(100)), 0.01);
  FastFloorRenderer fast(scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0), tex);
  const auto T = downward(0, 0, 1.2, 0, 0, 0);
  SensorEffects fx;
  fx.noise_sigma = 3.0;
  fx.noise_seed = 5;
  const cv::Mat a = render_fast(fast, T, fx);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  CHECK(mean[0] == Approx(100.0).margin(0.05));
  CHECK(sd[0] == Approx(3.0).margin(0.1));  // rounding adds 1/12 to the variance
  const cv::Mat again = render_fast(fast, T, fx);
  CHECK(cv::norm(a, again, cv::NORM_INF) == 0.0);
  fx.noise_seed = 6;
  const cv::Mat other = render_fast(fast, T, fx);
  CHECK(cv::norm(a, other, cv::NORM_INF) > 0.0);
  // Neighbouring pixels are independent (the lanes do not repeat one another).
  cv::Mat f;
  a.convertTo(f, CV_64F, 1.0, -100.0);
  double lag1 = 0.0, lag16 = 0.0, var = 0.0;
  for (int v = 0; v < f.rows; ++v)
    for (int u = 0; u + 16 < f.cols; ++u) {
      const double p = f.at<double>(v, u);
      var += p * p;
      lag1 += p * f.at<double>(v, u + 1);
      lag16 += p * f.at<double>(v, u + 16);
    }
  CHECK(std::abs(lag1 / var) < 0.02);
  CHECK(std::abs(lag16 / var) < 0.02);
  // Gain and vignetting: the centre at the gain, the far corner darkened by the full amount.
  fx = SensorEffects{};
  fx.gain = 1.5;
  CHECK(render_fast(fast, T, fx).at<std::uint8_t>(248, 367) == 150);
  fx = SensorEffects{};
  fx.vignetting = 0.3;
  const PinholeRadtan& c = fast.camera();
  const int fu = c.cu > c.width / 2.0 ? 0 : c.width - 1;
  const int fv = c.cv > c.height / 2.0 ? 0 : c.height - 1;
  CHECK(render_fast(fast, T, fx).at<std::uint8_t>(fv, fu) == Approx(70).margin(1.0));
}

TEST_CASE("pixels that see no floor get the stated radiance and are counted") {
  auto tex = std::make_shared<FloorTexture>(cv::Mat(64, 64, CV_8U, cv::Scalar(100)), 0.01);
  FastFloorRenderer fast(scaled_camera(firmware::builtin_vehicle().camera.calibration, 0.5), tex, 200.0f);
  const int w = fast.camera().width, h = fast.camera().height;
  // Looking at the horizon: the optical axis level, so the upper half sees sky.
  const cv::Mat horizon = render_fast(fast, downward(0, 0, 1.0, kPi / 2, 0, 0));
  CHECK(fast.stats().no_floor_pixels > static_cast<std::uint64_t>(w * h / 3));
  CHECK(fast.stats().no_floor_pixels < static_cast<std::uint64_t>(2 * w * h / 3));
  CHECK(horizon.at<std::uint8_t>(0, w / 2) == 200);
  CHECK(horizon.at<std::uint8_t>(h - 1, w / 2) == 100);
  // Under the floor: nothing but the stated value, with the sensor's gain.
  SensorEffects fx;
  fx.gain = 0.5;
  const cv::Mat under = render_fast(fast, downward(0, 0, -0.5, 0, 0, 0), fx);
  CHECK(fast.stats().no_floor_pixels == static_cast<std::uint64_t>(w * h));
  CHECK(cv::countNonZero(under != 100) == 0);
  CHECK(fast.stats().frames == 2);
}

TEST_CASE("a buffer too small for the image or a stride under the width is refused and counted") {
  auto tex = std::make_shared<FloorTexture>(cv::Mat(64, 64, CV_8U, cv::Scalar(100)), 0.01);
  FastFloorRenderer fast(scaled_camera(firmware::builtin_vehicle().camera.calibration, 0.25), tex);
  const int w = fast.camera().width, h = fast.camera().height;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>((w + 8) * h), 7);
  const auto T = downward(0, 0, 1.0, 0, 0, 0);
  CHECK_FALSE(fast.render(T, {}, {buf.data(), buf.size()}, static_cast<std::size_t>(w - 1)));
  CHECK_FALSE(fast.render(T, {}, {buf.data(), static_cast<std::size_t>((w + 8) * (h - 1))}, static_cast<std::size_t>(w + 8)));
  CHECK(fast.stats().rejected == 2);
  CHECK(fast.stats().frames == 0);
  CHECK(std::all_of(buf.begin(), buf.end(), [](std::uint8_t b) { return b == 7; }));
  // With a stride the padding stays untouched; the last row needs only its width.
  REQUIRE(fast.render(T, {}, {buf.data(), static_cast<std::size_t>((w + 8) * (h - 1) + w)}, static_cast<std::size_t>(w + 8)));
  CHECK(buf[static_cast<std::size_t>(w)] == 7);
  CHECK(buf[0] == 100);
  CHECK(buf[static_cast<std::size_t>((w + 8) * (h - 1) + w - 1)] == 100);
  CHECK(buf.back() == 7);
}

TEST_CASE("the fast renderer refuses a camera without pixels or focal length, and a missing texture") {
  auto tex = std::make_shared<FloorTexture>(cv::Mat(8, 8, CV_8U, cv::Scalar(1)), 0.01);
  PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 0.25);
  c.fu = 0.0;
  CHECK_THROWS_AS(FastFloorRenderer(c, tex), std::invalid_argument);
  CHECK_THROWS_AS(FastFloorRenderer(scaled_camera(firmware::builtin_vehicle().camera.calibration, 0.25), nullptr), std::invalid_argument);
}

// The AVX2 loops (taken on CPUs that have it) and the baseline loops are the
// same source compiled twice without FMA: a flight's frames, and so its
// flight.csv, do not depend on which the machine runs.
TEST_CASE("the fast renderer's AVX2 and baseline loops give the same bytes") {
  const PinholeRadtan c = scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0);
  auto tex = std::make_shared<FloorTexture>(mirror_tile(make_synthetic_texture(512, 5)), 0.0025);
  FastFloorRenderer automatic(c, tex, 30.0f);
  FastFloorRenderer baseline(c, tex, 30.0f);
  baseline.use_baseline();
  CHECK_FALSE(baseline.uses_avx2());
  SensorEffects fx;
  fx.gain = 1.1;
  fx.vignetting = 0.25;
  fx.noise_sigma = 2.0;
  fx.noise_seed = 11;
  const Eigen::Isometry3d poses[] = {
      downward(0.4, -0.3, 1.5, 0.0, 0.0, 0.7),        // levels 0-1
      downward(-1.2, 2.1, 0.4, 0.02, -0.03, -2.0),    // level 0
      downward(12.7, -8.1, 4.0, -0.05, 0.04, 1.1),    // levels 2-3
      downward(3.3, 1.0, 1.2, 1.3, -0.1, 2.5),        // towards the horizon: far levels and sky
      downward(40.3, -37.9, 1.6, 0.03, 0.0, -0.4),
  };
  std::uint64_t most_sky = 0;
  for (const auto& T : poses) {
    const cv::Mat a = render_fast(automatic, T, fx);
    const cv::Mat b = render_fast(baseline, T, fx);
    CHECK(cv::countNonZero(a != b) == 0);
    CHECK(automatic.stats().no_floor_pixels == baseline.stats().no_floor_pixels);
    most_sky = std::max(most_sky, automatic.stats().no_floor_pixels);
  }
  CHECK(most_sky > 0);  // the sky's pixels were compared too
}
