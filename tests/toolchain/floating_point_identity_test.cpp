// The Atom image must compute what the host computes, bit for bit, so that a
// replay or simulation on a workstation predicts the vehicle. The toolchain's
// -mfpmath=sse is what makes that true on i686: with x87 arithmetic the same
// code gives ...5749 instead of ...5376 below (measured; see toolchain/README.md).
//
// This test runs on both targets and compares against the bits the host
// computes, so it fails on whichever target drifts.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace {

// A damped pendulum with libm calls (sin, cos, atan2, sqrt, exp) in the loop:
// excess precision or a different libm path changes the last bits.
double integrate_pendulum() {
  double x = 0.1, v = 0, acc = 0;
  for (int i = 0; i < 100000; ++i) {
    const double a = -9.81 * std::sin(x) - 0.1 * v + 0.01 * std::cos(3 * x) +
                     std::atan2(v, 1.0 + x * x) * 1e-3 + std::sqrt(std::fabs(x)) * 1e-4 +
                     std::exp(-x * x) * 1e-4;
    v += a * 0.001;
    x += v * 0.001;
    acc += x * v;
  }
  return acc;
}

float iterate_float() {
  float f = 0.3f;
  for (int i = 0; i < 100000; ++i) f = f * 1.0001f + std::sin(f) * 1e-4f;
  return f;
}

}  // namespace

TEST_CASE("double arithmetic with libm gives the host's exact bits") {
  const double r = integrate_pendulum();
  std::uint64_t bits = 0;
  std::memcpy(&bits, &r, sizeof bits);
  CHECK(bits == 0xc01306b6ceaef5a7ull);
}

TEST_CASE("float arithmetic with libm gives the host's exact bits") {
  const float r = iterate_float();
  std::uint32_t bits = 0;
  std::memcpy(&bits, &r, sizeof bits);
  CHECK(bits == 0x46702623u);
}
