#include "hal/sim/camera/fast_floor_renderer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hal::sim::camera {

namespace {

// Noise lanes: independent xorshift32 streams advanced together, so the
// generator is a fixed-length loop of shifts and xors that vectorises.
constexpr int kLanes = 16;

std::uint64_t splitmix64(std::uint64_t& s) {
  s += 0x9e3779b97f4a7c15ULL;
  std::uint64_t z = s;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// log2 of x >= 1 (finite): the exponent plus log2 of the mantissa m in [1, 2)
// by the series 2/ln2 (t + t^3/3 + t^5/5 + t^7/7), t = (m - 1) / (m + 1) in
// [0, 1/3]; the first term left out is under 2e-5. Exact 0 at x = 1.
inline float log2_at_least_one(float x) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  const float e = static_cast<float>(static_cast<std::int32_t>(bits >> 23) - 127);
  const float m = std::bit_cast<float>((bits & 0x007fffffU) | 0x3f800000U);
  const float t = (m - 1.0f) / (m + 1.0f);
  const float t2 = t * t;
  return e + t * (2.8853900817779268f + t2 * (0.9617966939259756f + t2 * (0.5770780163555854f + t2 * 0.4121985831111324f)));
}

// Round half to even (as cv::saturate_cast / the exact renderer's convertTo)
// for 0 <= y <= 255: adding 1.5 * 2^23 leaves no fraction bits.
inline float round_even(float y) { return (y + 12582912.0f) - 12582912.0f; }

// Row stages, each a plain loop over pointers so that the vectoriser takes it.

// Mip level of each pixel from its footprint: the larger distance to the
// right neighbour's floor point (the left one's on the last column) and the
// lower (or upper) row's; a neighbour that misses the floor is NaN and does
// not count, as in the exact renderer.
void footprint_levels(const float* x, const float* y, const float* xn, const float* yn, int w, float inv_texel2,
                      float max_level, float* lod) {
  auto level = [inv_texel2, max_level](float ax, float ay, float bx, float by) {
    const float du2 = ax * ax + ay * ay, dv2 = bx * bx + by * by;
    float fp2 = 0.0f;
    fp2 = du2 > fp2 ? du2 : fp2;
    fp2 = dv2 > fp2 ? dv2 : fp2;
    const float ratio = std::max(fp2 * inv_texel2, 1.0f);
    return std::min(0.5f * log2_at_least_one(ratio), max_level);
  };
  for (int u = 0; u + 1 < w; ++u) lod[u] = level(x[u + 1] - x[u], y[u + 1] - y[u], xn[u] - x[u], yn[u] - y[u]);
  const int l = w - 1;
  lod[l] = level(x[l - 1] - x[l], y[l - 1] - y[l], xn[l] - x[l], yn[l] - y[l]);
}

// Sum of four 16-bit uniforms per pixel from the lanes, centred and scaled.
void noise_row(std::uint32_t* lanes, int chunks, float scale, float* out) {
  for (int c = 0; c < chunks; ++c) {
    for (int i = 0; i < kLanes; ++i) {
      std::uint32_t s = lanes[i];
      s ^= s << 13;
      s ^= s >> 17;
      s ^= s << 5;
      const std::uint32_t a = s;
      s ^= s << 13;
      s ^= s >> 17;
      s ^= s << 5;
      lanes[i] = s;
      const std::uint32_t sum = (a & 0xffffU) + (a >> 16) + (s & 0xffffU) + (s >> 16);
      out[c * kLanes + i] = static_cast<float>(static_cast<std::int32_t>(sum) - 131070) * scale;
    }
  }
}

// Gain, vignetting (1 - vignetting * r^2 / r_corner^2, r^2 split into the
// column's and the row's part) and noise, rounded and saturated to 8 bits.
void expose_row(const float* radiance, const float* noise, const float* vig_u, float vig_v, float gain,
                float vignetting, int w, std::uint8_t* dst) {
  for (int u = 0; u < w; ++u) {
    float g = radiance[u] * gain * (1.0f - vignetting * (vig_u[u] + vig_v)) + noise[u];
    g = std::min(std::max(g, 0.0f), 255.0f);
    dst[u] = static_cast<std::uint8_t>(static_cast<int>(round_even(g)));
  }
}

// Where each pixel's trilinear taps are: for its two mip levels the index
// of the upper left texel (in the layout the constructor made) and the
// bilinear fractions, and the blend between the levels. Integer work is
// shifts, masks and adds; the one product (row * stride) is exact in float
// (the constructor keeps the texture under 2^24 texels).
struct Taps {
  std::int32_t* idx0;
  std::int32_t* idx1;
  float *au0, *av0, *au1, *av1, *blend;
};

struct LevelTap {
  std::int32_t idx;
  float au, av;
};

inline LevelTap level_tap(float x, float y, std::int32_t l, float inv_texel, float w0, float h0, float stride) {
  const float p = std::bit_cast<float>(static_cast<std::uint32_t>(127 - l) << 23);  // 2^-l
  const float s = inv_texel * p;
  // Texel centres at integer + 0.5 in texel units.
  const float u = x * s - 0.5f, v = y * s - 0.5f;
  std::int32_t iu = static_cast<std::int32_t>(u), iv = static_cast<std::int32_t>(v);
  iu -= static_cast<float>(iu) > u ? 1 : 0;  // floor
  iv -= static_cast<float>(iv) > v ? 1 : 0;
  const std::int32_t mask_w = static_cast<std::int32_t>(w0 * p) - 1, mask_h = static_cast<std::int32_t>(h0 * p) - 1;
  const std::int32_t row = static_cast<std::int32_t>(2.0f * h0) - 2 * (mask_h + 1) + l + (iv & mask_h);
  return {static_cast<std::int32_t>(static_cast<float>(row) * stride) + (iu & mask_w), u - static_cast<float>(iu),
          v - static_cast<float>(iv)};
}

void trilinear_taps(const float* __restrict x, const float* __restrict y, const float* __restrict lod, int w,
                    float inv_texel, float w0, float h0, float stride, float max_level, std::int32_t* __restrict idx0,
                    std::int32_t* __restrict idx1, float* __restrict au0, float* __restrict av0, float* __restrict au1,
                    float* __restrict av1, float* __restrict blend) {
  const std::int32_t top = static_cast<std::int32_t>(max_level);
  for (int u = 0; u < w; ++u) {
    // A miss (NaN) becomes some in-range texel; its value is replaced later.
    const float xu = x[u] == x[u] ? x[u] : 0.0f, yu = y[u] == y[u] ? y[u] : 0.0f;
    const float l = lod[u];
    const std::int32_t l0 = static_cast<std::int32_t>(l);
    const std::int32_t l1 = l0 < top ? l0 + 1 : top;
    blend[u] = l - static_cast<float>(l0);
    const LevelTap a = level_tap(xu, yu, l0, inv_texel, w0, h0, stride);
    const LevelTap b = level_tap(xu, yu, l1, inv_texel, w0, h0, stride);
    idx0[u] = a.idx;
    au0[u] = a.au;
    av0[u] = a.av;
    idx1[u] = b.idx;
    au1[u] = b.au;
    av1[u] = b.av;
  }
}

// The eight texture reads, alone in a loop (a gather does not vectorise
// here), so that the blends after them can be vectorised.
void gather_taps(const float* __restrict texels, int stride, const std::int32_t* __restrict idx0,
                 const std::int32_t* __restrict idx1, int w, float* __restrict t) {
  const std::size_t n = static_cast<std::size_t>(w);
  for (std::size_t u = 0; u < n; ++u) {
    const float* p = texels + idx0[u];
    const float* q = texels + idx1[u];
    t[u] = p[0];
    t[n + u] = p[1];
    t[2 * n + u] = p[stride];
    t[3 * n + u] = p[stride + 1];
    t[4 * n + u] = q[0];
    t[5 * n + u] = q[1];
    t[6 * n + u] = q[stride];
    t[7 * n + u] = q[stride + 1];
  }
}

// Bilinear in each level, then the blend; a pixel that misses the floor gets `sky`.
void blend_taps(const float* __restrict t, const float* __restrict au0, const float* __restrict av0,
                const float* __restrict au1, const float* __restrict av1, const float* __restrict blend,
                const float* __restrict x, int w, float sky, float* __restrict out) {
  const std::size_t n = static_cast<std::size_t>(w);
  for (std::size_t u = 0; u < n; ++u) {
    const float top0 = t[u] + au0[u] * (t[n + u] - t[u]);
    const float bot0 = t[2 * n + u] + au0[u] * (t[3 * n + u] - t[2 * n + u]);
    const float v0 = top0 + av0[u] * (bot0 - top0);
    const float top1 = t[4 * n + u] + au1[u] * (t[5 * n + u] - t[4 * n + u]);
    const float bot1 = t[6 * n + u] + au1[u] * (t[7 * n + u] - t[6 * n + u]);
    const float v1 = top1 + av1[u] * (bot1 - top1);
    const float g = v0 + blend[u] * (v1 - v0);
    out[u] = x[u] == x[u] ? g : sky;
  }
}

// Pixels whose ray missed the floor (NaN floor point).
int count_misses(const float* x, int w) {
  int n = 0;
  for (int u = 0; u < w; ++u) n += x[u] == x[u] ? 0 : 1;
  return n;
}

}  // namespace

FastFloorRenderer::FastFloorRenderer(const PinholeRadtan& camera, std::shared_ptr<const FloorTexture> texture,
                                     float no_floor_radiance)
    : cam_(camera), tex_(std::move(texture)), no_floor_(no_floor_radiance) {
  if (cam_.width < 2 || cam_.height < 2 || !(cam_.fu > 0.0) || !(cam_.fv > 0.0)) {
    throw std::invalid_argument("FastFloorRenderer: the camera needs at least 2x2 pixels and positive focal lengths");
  }
  if (!tex_) throw std::invalid_argument("FastFloorRenderer: no texture");
  const int w = cam_.width, h = cam_.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);

  // Rays: the exact renderer's undistortion, once.
  ray_x_.resize(n);
  ray_y_.resize(n);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector2d r = undistort_pixel(cam_, {u, v});
      const std::size_t k = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      ray_x_[k] = static_cast<float>(r.x());
      ray_y_[k] = static_cast<float>(r.y());
    }

  // Texture: every level below the one before, all with level 0's stride
  // (its width + 1), each padded with a copy of its first column and row;
  // level l (w0 / 2^l by h0 / 2^l) then starts at row 2 h0 - 2 h0 / 2^l + l,
  // which the per-pixel pass computes instead of looking it up.
  const double texel = tex_->metres_per_texel();
  const int w0 = tex_->mip(0).cols, h0 = tex_->mip(0).rows;
  stride_ = w0 + 1;
  int rows = 0;
  for (int l = 0; l < tex_->levels(); ++l) {
    const cv::Mat& m = tex_->mip(l);
    CV_Assert(m.type() == CV_32F && m.cols == (w0 >> l) && m.rows == (h0 >> l) && rows == 2 * h0 - 2 * m.rows + l);
    rows += m.rows + 1;
  }
  if (static_cast<double>(rows) * stride_ > 16777216.0) {
    throw std::invalid_argument("FastFloorRenderer: texture larger than 2048 x 2048 texels");
  }
  texels_.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(stride_), 0.0f);
  for (int l = 0, row = 0; l < tex_->levels(); ++l) {
    const cv::Mat& m = tex_->mip(l);
    for (int j = 0; j <= m.rows; ++j, ++row) {
      const float* src = m.ptr<float>(j % m.rows);
      float* dst = texels_.data() + static_cast<std::size_t>(row) * static_cast<std::size_t>(stride_);
      std::copy(src, src + m.cols, dst);
      dst[m.cols] = src[0];
    }
  }
  w0_ = static_cast<float>(w0);
  h0_ = static_cast<float>(h0);
  inv_texel_ = static_cast<float>(1.0 / texel);
  period_x_ = tex_->mip(0).cols * texel;
  period_y_ = tex_->mip(0).rows * texel;
  inv_texel2_ = static_cast<float>(1.0 / (texel * texel));
  max_level_ = static_cast<float>(tex_->levels() - 1);
  far_ = static_cast<float>(4.0e6 * texel);  // 4e6 texels: exact in float, far inside int

  // Vignetting as the exact renderer's: 1 - vignetting * r^2 / r_corner^2.
  const double rc2 = std::pow(std::max(cam_.cu, w - cam_.cu), 2) + std::pow(std::max(cam_.cv, h - cam_.cv), 2);
  inv_rc2_ = static_cast<float>(1.0 / rc2);
  vig_u_.resize(static_cast<std::size_t>(w));
  for (int u = 0; u < w; ++u) vig_u_[static_cast<std::size_t>(u)] = static_cast<float>((u - cam_.cu) * (u - cam_.cu) / rc2);

  for (int i = 0; i < 3; ++i) {
    px_[i].resize(static_cast<std::size_t>(w));
    py_[i].resize(static_cast<std::size_t>(w));
  }
  lod_.resize(static_cast<std::size_t>(w));
  for (auto* t : {&idx0_, &idx1_}) t->resize(static_cast<std::size_t>(w));
  texture_taps_.resize(8 * static_cast<std::size_t>(w));
  for (auto* t : {&au0_, &av0_, &au1_, &av1_, &blend_}) t->resize(static_cast<std::size_t>(w));
  radiance_.resize(static_cast<std::size_t>(w));
  noise_.resize(static_cast<std::size_t>((w + kLanes - 1) / kLanes * kLanes));
  lanes_.resize(kLanes);
}

void FastFloorRenderer::floor_points(int v, float cx, float cy, float h, const float* R, bool above_floor, float* x,
                                     float* y) const {
  const int w = cam_.width;
  const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(w);
  const float* rx = ray_x_.data() + row;
  const float* ry = ray_y_.data() + row;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float far = far_;
  // A ray meets the floor when it points down (the exact renderer's -1e-9).
  const float down = above_floor ? -1e-9f : -std::numeric_limits<float>::infinity();
  for (int u = 0; u < w; ++u) {
    const float dx = R[0] * rx[u] + R[1] * ry[u] + R[2];
    const float dy = R[3] * rx[u] + R[4] * ry[u] + R[5];
    const float dz = R[6] * rx[u] + R[7] * ry[u] + R[8];
    const float lambda = -h / dz;
    const float X = std::min(std::max(cx + lambda * dx, -far), far);
    const float Y = std::min(std::max(cy + lambda * dy, -far), far);
    const bool hit = dz < down;
    x[u] = hit ? X : nan;
    y[u] = hit ? Y : nan;
  }
}

bool FastFloorRenderer::render(const Eigen::Isometry3d& T_WC, const SensorEffects& fx, std::span<std::uint8_t> out,
                               std::size_t stride) {
  const int w = cam_.width, hgt = cam_.height;
  const std::size_t uw = static_cast<std::size_t>(w);
  if (stride < uw || out.size() < stride * static_cast<std::size_t>(hgt - 1) + uw) {
    ++stats_.rejected;
    return false;
  }
  float R[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R[3 * i + j] = static_cast<float>(T_WC.linear()(i, j));
  const Eigen::Vector3d C = T_WC.translation();
  const bool above_floor = C.z() > 0.0;
  // The camera's place within one tile: every level repeats with the same
  // period in metres, so this changes no texel and keeps the floats small.
  const float cx = static_cast<float>(C.x() - std::floor(C.x() / period_x_) * period_x_);
  const float cy = static_cast<float>(C.y() - std::floor(C.y() / period_y_) * period_y_);
  const float h = static_cast<float>(C.z());

  const float gain = static_cast<float>(fx.gain);
  const float vig = static_cast<float>(fx.vignetting);
  const bool noisy = fx.noise_sigma > 0.0;
  // Sum of four 16-bit uniforms: mean 131070, variance (65536^2 - 1) / 3.
  const float noise_scale = static_cast<float>(fx.noise_sigma / std::sqrt((65536.0 * 65536.0 - 1.0) / 3.0));
  if (noisy) {
    std::uint64_t s = fx.noise_seed;
    for (int i = 0; i < kLanes; ++i) {
      const auto x = static_cast<std::uint32_t>(splitmix64(s) >> 32);
      lanes_[static_cast<std::size_t>(i)] = x != 0 ? x : 0x9e3779b9U;
    }
  }

  const float inv_t2 = inv_texel2_, max_level = max_level_;
  float* rows_x[3] = {px_[0].data(), px_[1].data(), px_[2].data()};
  float* rows_y[3] = {py_[0].data(), py_[1].data(), py_[2].data()};
  // rows_*[0]: row v - 1, [1]: row v, [2]: row v + 1.
  floor_points(0, cx, cy, h, R, above_floor, rows_x[1], rows_y[1]);
  std::uint64_t misses = 0;
  for (int v = 0; v < hgt; ++v) {
    if (v + 1 < hgt) floor_points(v + 1, cx, cy, h, R, above_floor, rows_x[2], rows_y[2]);
    const float* x = rows_x[1];
    const float* y = rows_y[1];
    // The lower neighbour, or the upper one on the last row (as the exact renderer).
    const float* xn = v + 1 < hgt ? rows_x[2] : rows_x[0];
    const float* yn = v + 1 < hgt ? rows_y[2] : rows_y[0];

    footprint_levels(x, y, xn, yn, w, inv_t2, max_level, lod_.data());
    const float* lod = lod_.data();

    const Taps taps{idx0_.data(), idx1_.data(), au0_.data(), av0_.data(), au1_.data(), av1_.data(), blend_.data()};
    trilinear_taps(x, y, lod, w, inv_texel_, w0_, h0_, static_cast<float>(stride_), max_level, taps.idx0, taps.idx1,
                   taps.au0, taps.av0, taps.au1, taps.av1, taps.blend);
    gather_taps(texels_.data(), stride_, taps.idx0, taps.idx1, w, texture_taps_.data());
    blend_taps(texture_taps_.data(), taps.au0, taps.av0, taps.au1, taps.av1, taps.blend, x, w, no_floor_,
               radiance_.data());
    misses += static_cast<std::uint64_t>(count_misses(x, w));

    float* nz = noise_.data();
    if (noisy) {
      noise_row(lanes_.data(), static_cast<int>(noise_.size()) / kLanes, noise_scale, nz);
    } else {
      std::fill(nz, nz + noise_.size(), 0.0f);
    }
    const float dv = static_cast<float>(v) - static_cast<float>(cam_.cv);
    expose_row(radiance_.data(), nz, vig_u_.data(), dv * dv * inv_rc2_, gain, vig, w,
               out.data() + static_cast<std::size_t>(v) * stride);

    // Rotate the rows: v becomes v - 1, v + 1 becomes v.
    std::swap(rows_x[0], rows_x[1]);
    std::swap(rows_y[0], rows_y[1]);
    std::swap(rows_x[1], rows_x[2]);
    std::swap(rows_y[1], rows_y[2]);
  }
  stats_.no_floor_pixels = misses;
  ++stats_.frames;
  return true;
}

}  // namespace hal::sim::camera
