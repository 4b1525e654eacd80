// Mean brightness and the exposure step, with numbers worked out by hand.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "drivers/ueye/exposure_control.hpp"

using namespace drivers::ueye;
using hal::kNsPerMs;

TEST_CASE("mean brightness samples every step-th pixel of every step-th row, starting half a step in") {
  // 16 x 4 image, stride 20; with step 2 the samples are x = 1,3,..,15 of rows 1 and 3.
  std::vector<std::uint8_t> img(20 * 4, 0);
  for (std::uint32_t x = 0; x < 16; ++x) {
    img[1 * 20 + x] = static_cast<std::uint8_t>(x % 2 ? 100 : 7);  // odd columns 100
    img[3 * 20 + x] = static_cast<std::uint8_t>(x % 2 ? 50 : 7);
  }
  img[1 * 20 + 17] = 255;  // padding beyond the width never counts
  CHECK(mean_brightness(img.data(), 16, 4, 20, 2) == Approx(75.0));
  CHECK(mean_brightness(img.data(), 16, 4, 20, 1) == Approx((8 * 100 + 8 * 7 + 8 * 50 + 8 * 7) / 64.0));
  CHECK(mean_brightness(nullptr, 16, 4, 20, 2) == 0.0);
}

TEST_CASE("inside the deadband the setting does not change") {
  ExposureControlConfig c;
  const ExposureSetting s{5 * kNsPerMs, 10};
  CHECK(next_exposure(c, s, 100.0) == s);
  CHECK(next_exposure(c, s, 107.9) == s);
  CHECK(next_exposure(c, s, 92.1) == s);
}

TEST_CASE("a dark image lengthens the exposure by the ratio to the power of the loop gain") {
  ExposureControlConfig c;
  const ExposureSetting next = next_exposure(c, {4 * kNsPerMs, 0}, 50.0);  // ratio 2
  CHECK(next.exposure == std::llround(4e6 * std::pow(2.0, 0.7)));
  CHECK(next.gain == 0);
  // A step is limited to x2 even for a black image.
  const ExposureSetting black = next_exposure(c, {4 * kNsPerMs, 0}, 0.0);
  CHECK(black.exposure == std::llround(4e6 * std::pow(2.0, 0.7)));
}

TEST_CASE("gain rises only once the exposure is at its maximum, and falls first when too bright") {
  ExposureControlConfig c;
  c.loop_gain = 1.0;
  // 20 ms (the maximum) and half as bright as wanted: gain doubles the brightness: 1 + 0.02 g = 2.
  ExposureSetting s = next_exposure(c, {20 * kNsPerMs, 0}, 50.0);
  CHECK(s.exposure == 20 * kNsPerMs);
  CHECK(s.gain == 50);
  // Too bright with gain 50 at 10 ms: the total halves; exposure first computed at gain 0,
  // so the result is 10 ms at gain 0 (1.0 x 10 ms = half of 2.0 x 10 ms).
  s = next_exposure(c, {10 * kNsPerMs, 50}, 200.0);
  CHECK(s.gain == 0);
  CHECK(s.exposure == 10 * kNsPerMs);
  // The limits hold.
  s = next_exposure(c, {20 * kNsPerMs, 100}, 10.0);
  CHECK(s.exposure == 20 * kNsPerMs);
  CHECK(s.gain == 100);
  s = next_exposure(c, {c.min_exposure, 0}, 250.0);
  CHECK(s.exposure == c.min_exposure);
}

TEST_CASE("a saturated image at least halves the exposure") {
  ExposureControlConfig c;
  c.loop_gain = 1.0;
  CHECK(next_exposure(c, {8 * kNsPerMs, 0}, 255.0).exposure == 4 * kNsPerMs);
}
