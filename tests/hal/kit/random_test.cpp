// The kit's generator draws the same bits on every platform: fixed vectors,
// compared bit for bit. The same program runs in the host build and, through
// qemu, in the Atom (i686) build.
#include "hal/kit/random.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include <catch2/catch.hpp>

using namespace hal::kit;

namespace {
// Distance in units in the last place between two finite doubles of one sign.
std::uint64_t ulps(double a, double b) {
  const auto ia = std::bit_cast<std::uint64_t>(a), ib = std::bit_cast<std::uint64_t>(b);
  return ia > ib ? ia - ib : ib - ia;
}
}  // namespace

TEST_CASE("splitmix64 from seed 0 gives the published reference outputs") {
  // The reference implementation's first outputs (Vigna's splitmix64.c), also
  // worked out here with Python's integers.
  constexpr std::array<std::uint64_t, 8> kExpected = {
      0xE220A8397B1DCDAFull, 0x6E789E6AA1B965F4ull, 0x06C45D188009454Full, 0xF88BB8A8724C81ECull,
      0x1B39896A51A8749Bull, 0x53CB9F0C747EA2EAull, 0x2C829ABE1F4532E1ull, 0xC584133AC916AB3Cull};
  SplitMix64 g(0);
  for (const std::uint64_t want : kExpected) CHECK(g.next() == want);
}

TEST_CASE("splitmix64 from seed 42 gives fixed outputs and reseeding restarts the stream") {
  constexpr std::array<std::uint64_t, 6> kExpected = {0xBDD732262FEB6E95ull, 0x28EFE333B266F103ull,
                                                      0x47526757130F9F52ull, 0x581CE1FF0E4AE394ull,
                                                      0x09BC585A244823F2ull, 0xDE4431FA3C80DB06ull};
  Random r(42);
  for (const std::uint64_t want : kExpected) CHECK(r.next() == want);
  r.reseed(42);
  CHECK(r.next() == kExpected[0]);
}

TEST_CASE("the first normal deviates of seed 42 are fixed bits within 2 ulp of Box-Muller worked to 50 digits") {
  // Pinned: what the kit gives (host and i686 must agree to the bit).
  constexpr std::array<double, 8> kPinned = {
      0x1.a8ac4b546f503p-2, 0x1.4e2c3bafb6395p-1,  -0x1.c8a54f4e91a8p-1,  0x1.53ab5d4785912p+0,
      0x1.bac69cd4142c5p+0, -0x1.e2279a49132e4p+0, 0x1.175b8fd2de8c6p-1,  -0x1.a82663feedf17p+0};
  // sqrt(-2 ln u1) cos/sin(2 pi u2) of the same u1, u2, worked with Python's
  // decimal module at 50 digits and rounded to double: the kit's own log and
  // sin/cos are accurate, not just repeatable.
  constexpr std::array<double, 8> kExact = {
      0x1.a8ac4b546f504p-2, 0x1.4e2c3bafb6394p-1,  -0x1.c8a54f4e91a81p-1, 0x1.53ab5d4785913p+0,
      0x1.bac69cd4142c6p+0, -0x1.e2279a49132e4p+0, 0x1.175b8fd2de8c6p-1,  -0x1.a82663feedf17p+0};
  Random r(42);
  for (std::size_t i = 0; i < kPinned.size(); ++i) {
    const double x = r.normal();
    INFO("deviate " << i);
    CHECK(std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(kPinned[i]));
    CHECK(ulps(x, kExact[i]) <= 2);
  }
}

TEST_CASE("uniform draws are fixed bits and stay in their half-open interval") {
  Random r(7);
  CHECK(r.uniform(-2.0, 3.0) == -0x1.a092d14840bcp-5);
  CHECK(r.uniform(-2.0, 3.0) == -0x1.ea82cfc83ad22p+0);
  CHECK(r.uniform(-2.0, 3.0) == 0x1.407ca141d2baep+1);
  // The extremes of the bits: 0 gives a, all ones stays below b (and below 1).
  CHECK(unit_from_bits(0) == 0.0);
  CHECK(unit_from_bits(~0ull) == 1.0 - 0x1.0p-53);
  CHECK(nonzero_unit_from_bits(0) == 0x1.0p-54);
  CHECK(nonzero_unit_from_bits(~0ull) == 1.0);  // 1 - 2^-54 rounds up: (0, 1], as the simulator always drew
  CHECK(nonzero_unit_from_bits(~0ull - (1ull << 11)) < 1.0);
  Random s(11);
  double lo = 1.0, hi = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double x = s.uniform(0.25, 0.5);
    REQUIRE(x >= 0.25);
    REQUIRE(x < 0.5);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  CHECK(lo < 0.2501);
  CHECK(hi > 0.4999);
  CHECK(s.uniform(1.0, 1.0) == 1.0);  // empty interval: a
}

TEST_CASE("normal deviates have mean 0 and variance 1 and below(n) covers 0 to n-1 evenly") {
  Random r(2024);
  constexpr int kN = 200000;
  double sum = 0.0, sum2 = 0.0;
  int beyond3 = 0;
  for (int i = 0; i < kN; ++i) {
    const double x = r.normal();
    sum += x;
    sum2 += x * x;
    beyond3 += std::abs(x) > 3.0 ? 1 : 0;
  }
  CHECK(sum / kN == Approx(0.0).margin(0.01));  // 4.5 standard errors
  CHECK(sum2 / kN == Approx(1.0).margin(0.015));
  CHECK(beyond3 == Approx(0.0027 * kN).epsilon(0.15));  // two-sided 3-sigma tail
  std::array<int, 7> count{};
  for (int i = 0; i < 70000; ++i) ++count[r.below(7)];
  for (const int c : count) CHECK(c == Approx(10000).epsilon(0.05));
}

TEST_CASE("the portable log and sine and cosine agree with the C library to 2 ulp") {
  SplitMix64 g(99);
  for (int i = 0; i < 20000; ++i) {
    const double u = nonzero_unit_from_bits(g.next());
    REQUIRE(ulps(portable_log(u), std::log(u)) <= 2);
    double s = 0.0, c = 0.0;
    portable_sincos_turns(u, s, c);
    // The library's sin(2 pi u) carries the rounding of 2 pi u itself (up to
    // one ulp of 2 pi): compare absolutely.
    REQUIRE(std::abs(s - std::sin(2.0 * 3.14159265358979323846 * u)) < 1e-15);
    REQUIRE(std::abs(c - std::cos(2.0 * 3.14159265358979323846 * u)) < 1e-15);
  }
  CHECK(portable_log(1.0) == 0.0);
  CHECK(ulps(portable_log(2.0), 0.6931471805599453) <= 1);
  CHECK(ulps(portable_log(0x1.0p-1074), -744.4400719213812) <= 1);  // the smallest subnormal
  CHECK(std::isnan(portable_log(-1.0)));
  CHECK(portable_log(0.0) == -std::numeric_limits<double>::infinity());
  double s = 0.0, c = 0.0;
  portable_sincos_turns(0.25, s, c);  // a quarter turn is exact
  CHECK(s == 1.0);
  CHECK(c == 0.0);
  portable_sincos_turns(0.5, s, c);
  CHECK(s == 0.0);
  CHECK(c == -1.0);
}
