#pragma once
// Random numbers that are the same bits on every platform: splitmix64
// (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014) for the bits, and doubles made from them with integer and
// IEEE-754 basic operations only (+ - * / sqrt, correctly rounded on every
// conforming machine). The C++ library's distributions (std::normal_distribution,
// std::uniform_real_distribution) and its log/sin/cos are not specified to
// the bit and differ between libraries and between glibc's x86_64 and i386
// builds, so nothing here calls them.
//
// The sameness holds where the compiler evaluates each operation in double
// precision without fusing a multiply and an add: x86_64 (SSE2) and the
// Atom build (-mfpmath=sse, no FMA). A build for a machine with FMA must add
// -ffp-contract=off; tests/hal/kit/random_test.cpp pins the bits and fails
// otherwise.
#include <bit>
#include <cmath>
#include <cstdint>

namespace hal::kit {

// splitmix64's output function: a bijective mix of 64 bits.
constexpr std::uint64_t mix64(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A seed for one of several independent streams drawn from one run's seed.
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  return mix64(seed * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull + 0x94D049BB133111EBull);
}

// splitmix64; a UniformRandomBitGenerator, so std::shuffle and the like take it.
class SplitMix64 {
 public:
  using result_type = std::uint64_t;
  constexpr explicit SplitMix64(std::uint64_t seed = 0) noexcept : state_(seed) {}
  constexpr std::uint64_t next() noexcept { return mix64(state_ += 0x9E3779B97F4A7C15ull); }
  constexpr std::uint64_t operator()() noexcept { return next(); }
  static constexpr result_type min() noexcept { return 0; }
  static constexpr result_type max() noexcept { return ~result_type{0}; }
  constexpr void reseed(std::uint64_t seed) noexcept { state_ = seed; }

 private:
  std::uint64_t state_;
};

// The top 53 bits as a double in [0, 1); and shifted by half a step, in
// (0, 1] (never 0, for a logarithm; 1 only when all 53 bits are set, since
// 1 - 2^-54 rounds up).
constexpr double unit_from_bits(std::uint64_t bits) noexcept {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}
constexpr double nonzero_unit_from_bits(std::uint64_t bits) noexcept {
  return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53;
}

// ln(x) for x > 0 (-inf for 0, NaN for x < 0 or NaN, +inf for +inf), from
// basic operations only; within 1.2 units in the last place of the exact value
// (measured against 50-digit references).
double portable_log(double x) noexcept;
// sin and cos of 2 pi u (u in turns), within 1.5 units in the last place for
// |u| <= 1 (u is reduced to the nearest quarter turn exactly); NaN for a
// non-finite u.
void portable_sincos_turns(double u, double& s, double& c) noexcept;

// One stream of draws: splitmix64 bits, uniform doubles, and normal deviates
// by Box-Muller (both values of a pair are used, the second kept for the
// next call).
class Random {
 public:
  explicit Random(std::uint64_t seed = 0) noexcept : bits_(seed) {}
  void reseed(std::uint64_t seed) noexcept {
    bits_.reseed(seed);
    have_spare_ = false;
  }

  std::uint64_t next() noexcept { return bits_.next(); }
  // In [0, n) for n > 0, from the top 32 bits (multiply-shift; the bias is
  // below n / 2^32).
  std::uint32_t below(std::uint32_t n) noexcept {
    return static_cast<std::uint32_t>(((bits_.next() >> 32) * n) >> 32);
  }
  double uniform() noexcept { return unit_from_bits(bits_.next()); }    // [0, 1)
  double uniform_nonzero() noexcept { return nonzero_unit_from_bits(bits_.next()); }  // (0, 1]
  // In [a, b) for a < b (a itself when b <= a).
  double uniform(double a, double b) noexcept {
    if (!(a < b)) return a;
    const double x = a + (b - a) * uniform();
    return x < b ? x : std::nextafter(b, a);  // a + (b - a) u can round up to b
  }
  // Standard normal.
  double normal() noexcept;
  double normal(double mean, double sigma) noexcept { return mean + sigma * normal(); }

 private:
  SplitMix64 bits_;
  double spare_ = 0.0;
  bool have_spare_ = false;
};

}  // namespace hal::kit
