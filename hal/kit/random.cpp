#include "hal/kit/random.hpp"

#include <array>
#include <cstddef>
#include <limits>

namespace hal::kit {

namespace {
// ln 2 split so that e * kLn2Hi is exact for any binary exponent e (fdlibm's split).
constexpr double kLn2Hi = 6.93147180369123816490e-01;
constexpr double kLn2Lo = 1.90821492927058770002e-10;
constexpr double kSqrt2 = 1.41421356237309504880;
constexpr std::uint64_t kExponentMask = 0x7FF0000000000000ull;
constexpr std::uint64_t kMantissaMask = 0x000FFFFFFFFFFFFFull;

constexpr double inv_factorial(int n) {
  double f = 1.0;
  for (int k = 2; k <= n; ++k) f *= k;
  return 1.0 / f;
}
// 1 / (2k+1) for k = 11..1, highest first (the atanh series of the log).
constexpr auto kAtanh = [] {
  std::array<double, 11> a{};
  for (int k = 11; k >= 1; --k) a[static_cast<std::size_t>(11 - k)] = 1.0 / (2 * k + 1);
  return a;
}();
// Taylor coefficients, highest first: sin (-1)^k / (2k+1)! for k = 9..1, cos (-1)^k / (2k)! for k = 9..1.
constexpr auto kSin = [] {
  std::array<double, 9> a{};
  for (int k = 9; k >= 1; --k) a[static_cast<std::size_t>(9 - k)] = (k % 2 ? -1.0 : 1.0) * inv_factorial(2 * k + 1);
  return a;
}();
constexpr auto kCos = [] {
  std::array<double, 9> a{};
  for (int k = 9; k >= 1; --k) a[static_cast<std::size_t>(9 - k)] = (k % 2 ? -1.0 : 1.0) * inv_factorial(2 * k);
  return a;
}();
}  // namespace

double portable_log(double x) noexcept {
  if (!(x > 0.0)) return x == 0.0 ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
  if (x == std::numeric_limits<double>::infinity()) return x;
  int e = 0;
  if (x < std::numeric_limits<double>::min()) {  // subnormal: scale into the normal range exactly
    x *= 0x1.0p54;
    e = -54;
  }
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  e += static_cast<int>((bits & kExponentMask) >> 52) - 1023;
  double m = std::bit_cast<double>((bits & kMantissaMask) | 0x3FF0000000000000ull);  // [1, 2)
  if (m > kSqrt2) {
    m *= 0.5;  // exact
    ++e;
  }
  // ln m = 2 atanh(t), t = (m - 1) / (m + 1), |t| <= 0.1716: the odd series
  // to t^23 is below half an ulp.
  const double f = m - 1.0;  // exact (Sterbenz)
  const double t = f / (2.0 + f);
  const double z = t * t;
  double p = kAtanh[0];
  for (std::size_t i = 1; i < kAtanh.size(); ++i) p = kAtanh[i] + z * p;
  const double ln_m = f - t * (f - 2.0 * z * p);  // = 2t + 2t z p, written around f for accuracy
  const double de = static_cast<double>(e);
  return de * kLn2Hi + (ln_m + de * kLn2Lo);
}

void portable_sincos_turns(double u, double& s, double& c) noexcept {
  if (!std::isfinite(u)) {
    s = c = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const double q = std::round(4.0 * u);  // nearest quarter turn; 4u and rounding are exact
  const double w = u - 0.25 * q;          // exact for |u| <= 1, |w| <= 1/8
  const double th = w * (2.0 * 3.14159265358979323846);
  const double z = th * th;  // <= (pi/4)^2
  // Taylor series to th^19 and th^18: the next terms are below 1e-19.
  double ps = kSin[0], pc = kCos[0];
  for (std::size_t i = 1; i < kSin.size(); ++i) {
    ps = kSin[i] + z * ps;
    pc = kCos[i] + z * pc;
  }
  const double sin_w = th + th * z * ps;
  const double cos_w = 1.0 + z * pc;
  const long long quadrant = static_cast<long long>(std::fmod(q, 4.0));  // exact
  switch ((quadrant + 4) % 4) {
    case 0: s = sin_w; c = cos_w; break;
    case 1: s = cos_w; c = -sin_w; break;
    case 2: s = -sin_w; c = -cos_w; break;
    default: s = -cos_w; c = sin_w; break;
  }
}

double Random::normal() noexcept {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  const double u1 = uniform_nonzero(), u2 = uniform_nonzero();
  const double r = std::sqrt(-2.0 * portable_log(u1));
  double s = 0.0, c = 0.0;
  portable_sincos_turns(u2, s, c);
  spare_ = r * s;
  have_spare_ = true;
  return r * c;
}

}  // namespace hal::kit
