#include "estimation/vo/image_health.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace estimation::vo {

namespace {

// Median of |L| for L ~ N(0, 36 sigma^2): 0.67449 * 6 sigma.
constexpr double kMedianAbsToSigma = 1.0 / (0.6744897501960817 * 6.0);
constexpr int kHistBins = 512;  // |L| beyond saturates (sigma > 120 grey levels)

int immerkaer(const std::uint8_t* up, const std::uint8_t* row, const std::uint8_t* down, int x) {
  const int a = up[x - 1] - 2 * up[x] + up[x + 1];
  const int b = row[x - 1] - 2 * row[x] + row[x + 1];
  const int c = down[x - 1] - 2 * down[x] + down[x + 1];
  return a - 2 * b + c;
}

// The 6 x 6 sums of 4 x 4 pixels of a 24 x 24 patch: each row read as three
// 8-byte words, the bytes summed pairwise inside the word (16-bit lanes, four
// rows at most 4 * 510: no overflow), then the lanes of each 4-pixel half.
// Byte order: little-endian (x86, i686).
void block_sums_4(const std::uint8_t* base, std::size_t stride, std::array<std::array<int, 6>, 6>& S) {
  constexpr std::uint64_t kLo8 = 0x00FF00FF00FF00FFULL;
  constexpr std::uint64_t kLo16 = 0x0000FFFF0000FFFFULL;
  for (std::size_t i = 0; i < 6; ++i) {
    std::uint64_t pairs[3] = {0, 0, 0};
    for (std::size_t r = 0; r < 4; ++r) {
      const std::uint8_t* p = base + (4 * i + r) * stride;
      for (std::size_t w = 0; w < 3; ++w) {
        std::uint64_t v;
        std::memcpy(&v, p + 8 * w, sizeof v);
        pairs[w] += (v & kLo8) + ((v >> 8) & kLo8);
      }
    }
    for (std::size_t w = 0; w < 3; ++w) {
      const std::uint64_t quads = (pairs[w] & kLo16) + ((pairs[w] >> 16) & kLo16);
      S[i][2 * w] = static_cast<int>(quads & 0xFFFFFFFFULL);
      S[i][2 * w + 1] = static_cast<int>(quads >> 32);
    }
  }
}

}  // namespace

double estimate_noise_sigma(const cv::Mat& grey8, int step) {
  if (grey8.empty() || grey8.type() != CV_8UC1 || grey8.rows < 3 || grey8.cols < 3) return 0.0;
  if (step < 1) step = 1;
  std::array<std::int32_t, kHistBins> hist{};
  std::int64_t n = 0;
  for (int y = 1; y + 1 < grey8.rows; y += step) {
    const std::uint8_t* up = grey8.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* row = grey8.ptr<std::uint8_t>(y);
    const std::uint8_t* down = grey8.ptr<std::uint8_t>(y + 1);
    for (int x = 1; x + 1 < grey8.cols; x += step) {
      const int a = std::min(std::abs(immerkaer(up, row, down, x)), kHistBins - 1);
      ++hist[static_cast<std::size_t>(a)];
      ++n;
    }
  }
  if (n == 0) return 0.0;
  // Median of the integer |L|, interpolated inside its bin: bin 0 holds the
  // continuous values [0, 0.5), bin k >= 1 holds [k - 0.5, k + 0.5).
  const double half = 0.5 * static_cast<double>(n);
  double below = 0.0;
  for (int k = 0; k < kHistBins; ++k) {
    const double h = static_cast<double>(hist[static_cast<std::size_t>(k)]);
    if (below + h >= half && h > 0.0) {
      const double lo = k == 0 ? 0.0 : k - 0.5;
      const double width = k == 0 ? 0.5 : 1.0;
      const double med = lo + width * (half - below) / h;
      return med * kMedianAbsToSigma;
    }
    below += h;
  }
  return (kHistBins - 1) * kMedianAbsToSigma;
}

ImageStats image_stats(const cv::Mat& grey8, int block, int step) {
  ImageStats st;
  if (grey8.empty() || grey8.type() != CV_8UC1 || grey8.rows < 3 || grey8.cols < 3) return st;
  block = std::max(block, 1);
  if (step <= 0) step = 9 * block;
  step = std::max(step, 6 * block);

  // Mean intensity on a lattice of 1/64 of the pixels.
  std::int64_t sum = 0, count = 0;
  for (int y = 0; y < grey8.rows; y += 8) {
    const std::uint8_t* row = grey8.ptr<std::uint8_t>(y);
    for (int x = 0; x < grey8.cols; x += 8) {
      sum += row[x];
      ++count;
    }
  }
  st.mean_intensity = static_cast<double>(sum) / static_cast<double>(count);

  // About 4000 noise samples whatever the frame size: the noise's share is
  // subtracted below, so its estimate must be good to a few percent.
  const int noise_step = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(grey8.total()) / 4000.0)));
  st.noise = estimate_noise_sigma(grey8, noise_step);

  // Sites: squares of 6 x 6 blocks, one every `step` pixels. In each, four
  // crosses of five blocks (centre, left, right, up, down) at the fine scale,
  // and one cross of 2x2-block groups at the coarse scale: structure that is
  // too fine for the coarse measure or too faint against the noise for the
  // fine one is still seen by the other.
  const int span = 6 * block;
  double e_fine = 0.0, e_coarse = 0.0;
  std::int64_t sites = 0;
  const int x_margin = (grey8.cols - span) % step / 2;
  const int y_margin = (grey8.rows - span) % step / 2;
  std::array<std::array<int, 6>, 6> S{};
  const std::size_t stride = grey8.step[0];
  for (int y = y_margin; y + span <= grey8.rows; y += step) {
    for (int x = x_margin; x + span <= grey8.cols; x += step) {
      // Block sums, one pass over the site's pixels.
      const std::uint8_t* base = grey8.data + static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x);
      if (block == 4) {
        block_sums_4(base, stride, S);
      } else {
        for (auto& row : S) row.fill(0);
        for (int r = 0; r < span; ++r) {
          const std::uint8_t* p = base + static_cast<std::size_t>(r) * stride;
          auto& srow = S[static_cast<std::size_t>(r / block)];
          for (std::size_t j = 0; j < 6; ++j) {
            int acc = 0;
            for (int c = 0; c < block; ++c) acc += p[c];
            srow[j] += acc;
            p += block;
          }
        }
      }
      for (int ci : {1, 4}) {
        for (int cj : {1, 4}) {
          const auto hx = static_cast<double>(S[ci][cj - 1] - 2 * S[ci][cj] + S[ci][cj + 1]);
          const auto hy = static_cast<double>(S[ci - 1][cj] - 2 * S[ci][cj] + S[ci + 1][cj]);
          e_fine += 0.125 * (hx * hx + hy * hy);  // mean over the four crosses and two directions
        }
      }
      auto group = [&](int i, int j) {
        return S[2 * i][2 * j] + S[2 * i][2 * j + 1] + S[2 * i + 1][2 * j] + S[2 * i + 1][2 * j + 1];
      };
      const auto gx = static_cast<double>(group(1, 0) - 2 * group(1, 1) + group(1, 2));
      const auto gy = static_cast<double>(group(0, 1) - 2 * group(1, 1) + group(2, 1));
      e_coarse += 0.5 * (gx * gx + gy * gy);
      ++sites;
    }
  }
  if (sites == 0) return st;
  const double n = static_cast<double>(sites);
  const double floor_sigma = std::max(st.noise, kMinNoiseSigma);
  // Scale k: blocks of a = block * k pixels; mean square of the second
  // difference of block means, against what independent pixel noise alone
  // gives: (1 + 4 + 1) sigma^2 / a^2.
  auto measure = [&](double e, int k, double& texture, double& snr) {
    const double a2 = static_cast<double>(block * k) * static_cast<double>(block * k);
    const double ms = e / n / (a2 * a2);
    texture = std::sqrt(std::max(0.0, ms - 6.0 * st.noise * st.noise / a2));
    snr = texture / std::sqrt(6.0 * floor_sigma * floor_sigma / a2);
  };
  double t_fine = 0.0, snr_fine = 0.0, t_coarse = 0.0, snr_coarse = 0.0;
  measure(e_fine, 1, t_fine, snr_fine);
  measure(e_coarse, 2, t_coarse, snr_coarse);
  const bool fine = snr_fine >= snr_coarse;
  st.texture = fine ? t_fine : t_coarse;
  st.texture_snr = fine ? snr_fine : snr_coarse;
  return st;
}

}  // namespace estimation::vo
