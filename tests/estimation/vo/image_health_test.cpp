// The frame checks of image_health.cpp: the noise estimate, and a texture
// measure that reads sensor noise, vignetting and slow shading as nothing and
// a real floor's structure as its amplitude, however dark, dull or blurred.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "estimation/vo/ground_plane_odometer.hpp"
#include "estimation/vo/image_health.hpp"
#include "tests/estimation/vo/synthetic_floor.hpp"

using namespace estimation::vo;

namespace {

struct Scene {
  int width = 752, height = 480;
  double base = 120.0;         // grey level of the floor
  double contrast = 0.0;       // texture standard deviation = 40 * contrast grey levels
  double shading = 0.0;        // amplitude of a slow shading across the frame, grey levels
  double vignetting = 0.0;     // relative darkening in the corners
  double blur_sigma = 0.0;     // Gaussian blur of the scene, pixels
  double noise_sigma = 0.0;    // Gaussian pixel noise, grey levels
  std::uint64_t seed = 1;
};

// The scene as a camera would deliver it: 8-bit, rounded and saturated.
cv::Mat render(const Scene& s) {
  cv::Mat img(s.height, s.width, CV_32F, cv::Scalar(s.base));
  if (s.contrast > 0.0) {
    cv::Mat tex;
    testing::procedural_texture(1024, s.seed, 1.0)(cv::Rect(0, 0, s.width, s.height)).convertTo(tex, CV_32F);
    img += (tex - 128.0) * s.contrast;
  }
  const double cu = 0.5 * s.width, cv_ = 0.5 * s.height, rc2 = cu * cu + cv_ * cv_;
  for (int y = 0; y < s.height; ++y) {
    float* row = img.ptr<float>(y);
    for (int x = 0; x < s.width; ++x) {
      double v = static_cast<double>(row[x]);
      v += s.shading * std::sin(2.0 * std::numbers::pi * x / s.width) * std::cos(2.0 * std::numbers::pi * y / s.height);
      v *= 1.0 - s.vignetting * ((x - cu) * (x - cu) + (y - cv_) * (y - cv_)) / rc2;
      row[x] = static_cast<float>(v);
    }
  }
  if (s.blur_sigma > 0.0) cv::GaussianBlur(img, img, cv::Size(0, 0), s.blur_sigma, s.blur_sigma, cv::BORDER_REFLECT);
  if (s.noise_sigma > 0.0) {
    cv::Mat n(img.size(), CV_32F);
    cv::RNG rng(s.seed * 7919 + 1);
    rng.fill(n, cv::RNG::NORMAL, 0.0, s.noise_sigma);
    img += n;
  }
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

int block_for(const Scene& s) { return s.width >= 640 ? 4 : 2; }

}  // namespace

TEST_CASE("Image statistics of black, flat, ramp and empty frames") {
  cv::Mat black(240, 320, CV_8UC1, cv::Scalar(0));
  cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(150));
  CHECK(image_stats(black).mean_intensity == 0.0);
  CHECK(image_stats(flat).mean_intensity == 150.0);
  CHECK(image_stats(flat).texture == 0.0);
  CHECK(image_stats(flat).noise < 0.1);
  // A ramp of 0.5 grey level per pixel has gradient but no structure to track.
  cv::Mat ramp(240, 320, CV_8UC1);
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) ramp.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(x / 2);
  CHECK(image_stats(ramp).texture < 0.05);
  CHECK(image_stats(cv::Mat()).mean_intensity == 0.0);
  CHECK(image_stats(cv::Mat()).texture == 0.0);
}

TEST_CASE("The noise estimate recovers the pixel noise of a flat frame within 10 percent") {
  for (double sigma : {1.0, 2.0, 4.0, 8.0}) {
    Scene s;
    s.noise_sigma = sigma;
    s.vignetting = 0.25;
    s.shading = 3.0;
    INFO("sigma " << sigma);
    CHECK(estimate_noise_sigma(render(s)) == Approx(sigma).epsilon(0.10));
  }
}

TEST_CASE("The noise estimate on a textured floor stays near the pixel noise") {
  Scene s;
  s.contrast = 0.5;
  s.noise_sigma = 2.0;
  s.blur_sigma = 1.0;
  const double n = estimate_noise_sigma(render(s));
  CHECK(n > 1.8);
  CHECK(n < 2.6);  // the texture adds a little, never the reverse
}

TEST_CASE("A flat floor under noise, vignetting and slow shading measures as textureless") {
  const HealthConfig h;
  for (double sigma : {1.0, 2.0, 4.0}) {
    for (int width : {752, 376}) {
      Scene s;
      s.width = width;
      s.height = width * 480 / 752;
      s.noise_sigma = sigma;
      s.vignetting = 0.25;
      s.shading = 3.0;
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        s.seed = seed;
        const ImageStats st = image_stats(render(s), block_for(s));
        INFO("sigma " << sigma << ", width " << width << ": texture " << st.texture << ", snr " << st.texture_snr
                      << ", noise " << st.noise);
        // The old measure (mean absolute gradient) read 2 grey levels of noise as 1.1.
        CHECK(st.texture_snr < 0.5 * h.min_texture_snr);
      }
    }
  }
}

TEST_CASE("Textured floors that are dark, dull or blurred measure above the threshold") {
  const HealthConfig h;
  struct Case {
    const char* name;
    double base, contrast, blur, noise;
  };
  const Case cases[] = {
      {"bright, contrasted", 128.0, 1.0, 0.0, 2.0},
      {"dark (mean 20, std 4)", 20.0, 0.1, 0.0, 2.0},
      {"dull (std 3 under noise 2)", 120.0, 0.075, 0.0, 2.0},
      {"blurred 2 px", 120.0, 0.5, 2.0, 2.0},
      {"blurred 3 px and dull", 120.0, 0.25, 3.0, 2.0},
      {"noise-free and dull", 120.0, 0.05, 0.0, 0.0},
  };
  for (const Case& c : cases) {
    for (int width : {752, 376}) {
      Scene s;
      s.width = width;
      s.height = width * 480 / 752;
      s.base = c.base;
      s.contrast = c.contrast;
      s.blur_sigma = c.blur;
      s.noise_sigma = c.noise;
      s.vignetting = 0.25;
      const ImageStats st = image_stats(render(s), block_for(s));
      INFO(c.name << ", width " << width << ": texture " << st.texture << ", snr " << st.texture_snr << ", noise "
                  << st.noise);
      CHECK(st.texture > 2.0 * h.min_texture);
      CHECK(st.texture_snr > 1.5 * h.min_texture_snr);
    }
  }
}

TEST_CASE("The texture measure takes the noise out: the same floor reads the same with and without noise") {
  Scene s;
  s.contrast = 0.2;
  const double clean = image_stats(render(s)).texture;
  s.noise_sigma = 3.0;
  const double noisy = image_stats(render(s)).texture;
  CHECK(clean > 1.0);
  CHECK(noisy == Approx(clean).epsilon(0.10));
  // and it is proportional to the floor's contrast
  s.noise_sigma = 0.0;
  s.contrast = 0.4;
  CHECK(image_stats(render(s)).texture == Approx(2.0 * clean).epsilon(0.05));
}

TEST_CASE("Stripes one block wide read their block second difference exactly, at both block sizes") {
  // Columns of `block` pixels alternating 100 / 120: neighbouring block means
  // differ by 20 across, so each horizontal second difference is
  // +-(120 - 2 * 100 + 120) = +-40 and each vertical one 0: texture
  // sqrt((40^2 + 0) / 2). No pixel noise (Immerkaer's mask is blind to
  // vertical edges); the coarse scale sees flat pairs of columns. 752x480
  // takes the word-wise block sums (block 4), 376x240 the plain loop (block 2).
  for (int block : {4, 2}) {
    const int w = block == 4 ? 752 : 376, h = block == 4 ? 480 : 240;
    cv::Mat img(h, w, CV_8UC1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x / block) % 2 ? 120 : 100);
    const ImageStats st = image_stats(img, block);
    INFO("block " << block << ": texture " << st.texture << ", noise " << st.noise);
    CHECK(st.noise < 0.1);
    CHECK(st.texture == Approx(40.0 / std::sqrt(2.0)).epsilon(1e-3));  // less the noise floor's tiny share
  }
}
