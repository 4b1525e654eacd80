#include "hal/kit/angles.hpp"

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

using namespace hal::kit;

TEST_CASE("wrap_angle maps into minus pi excluded to pi included: pi stays and minus pi becomes pi") {
  CHECK(wrap_angle(kPi) == kPi);
  CHECK(wrap_angle(-kPi) == kPi);
  CHECK(wrap_angle(0.0) == 0.0);
  CHECK(wrap_angle(3 * kPi) == Approx(kPi));
  CHECK(wrap_angle(-3 * kPi) == Approx(kPi));
  CHECK(wrap_angle(7 * kPi) == Approx(kPi));
  CHECK(wrap_angle(1.5 * kPi) == Approx(-0.5 * kPi));
  CHECK(wrap_angle(-1.5 * kPi) == Approx(0.5 * kPi));
  CHECK(wrap_angle(-3.5) == Approx(-3.5 + kTwoPi));
  CHECK(std::nextafter(-kPi, 0.0) == wrap_angle(std::nextafter(-kPi, 0.0)));  // just inside stays
  CHECK(wrap_angle(std::nextafter(kPi, 4.0)) < -3.14159);                    // just past pi goes round
}

TEST_CASE("wrap_angle returns an angle already in range bit for bit and whole turns as zero") {
  for (const double a : {0.3, -0.3, 3.14, -3.14, 1e-300, -2.0}) CHECK(wrap_angle(a) == a);
  for (int k = -50; k <= 50; ++k) {
    INFO("k = " << k);
    CHECK(std::abs(wrap_angle(k * kTwoPi)) < 1e-12);
    CHECK(wrap_angle(0.7 + k * kTwoPi) == Approx(0.7).margin(1e-12));
  }
  CHECK(std::abs(wrap_angle(1e6)) <= kPi);  // large angles reduce exactly (remainder is exact)
  CHECK(wrap_angle(1e6) == Approx(1e6 - 159155 * kTwoPi).margin(1e-9));
}

TEST_CASE("wrap_angle of NaN or infinity is NaN") {
  CHECK(std::isnan(wrap_angle(std::numeric_limits<double>::quiet_NaN())));
  CHECK(std::isnan(wrap_angle(std::numeric_limits<double>::infinity())));
  CHECK(std::isnan(wrap_angle(-std::numeric_limits<double>::infinity())));
}

TEST_CASE("angle_difference is the signed shortest turn also across the cut at pi") {
  CHECK(angle_difference(0.5, 0.2) == Approx(0.3));
  CHECK(angle_difference(-3.1, 3.1) == Approx(kTwoPi - 6.2));  // +0.083 across the cut
  CHECK(angle_difference(3.1, -3.1) == Approx(6.2 - kTwoPi));
  CHECK(angle_difference(kPi, 0.0) == kPi);                   // half a turn counts as +pi
  CHECK(angle_difference(0.0, kPi) == kPi);
  CHECK(interpolate_angle(3.1, -3.1, 0.5) == Approx(kPi));
  CHECK(interpolate_angle(3.1, -3.1, 0.25) == Approx(3.1 + 0.25 * (kTwoPi - 6.2)));
}

TEST_CASE("degrees and radians convert both ways") {
  CHECK(deg_to_rad(180.0) == kPi);
  CHECK(deg_to_rad(90.0) == Approx(kPi / 2));
  CHECK(rad_to_deg(kPi) == 180.0);
  CHECK(rad_to_deg(deg_to_rad(37.5)) == Approx(37.5));
  static_assert(deg_to_rad(0.0) == 0.0);
}
