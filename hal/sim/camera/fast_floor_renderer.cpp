#include "hal/sim/camera/fast_floor_renderer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "hal/kit/random.hpp"

namespace hal::sim::camera {

namespace {

// The row stages are inlined into each of the frame loops below, so that
// each is compiled (and vectorised) for that loop's instruction set.
#define MAV_STAGE [[gnu::always_inline]] inline

// Noise lanes: independent xorshift32 streams advanced together, so the
// generator is a fixed-length loop of shifts and xors that vectorises.
constexpr int kLanes = 16;

// log2 of x >= 1 (finite): the exponent plus log2 of the mantissa m in [1, 2)
// by the series 2/ln2 (t + t^3/3 + t^5/5 + t^7/7), t = (m - 1) / (m + 1) in
// [0, 1/3]; the first term left out is under 2e-5. Exact 0 at x = 1.
MAV_STAGE float log2_at_least_one(float x) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  const float e = static_cast<float>(static_cast<std::int32_t>(bits >> 23) - 127);
  const float m = std::bit_cast<float>((bits & 0x007fffffU) | 0x3f800000U);
  const float t = (m - 1.0f) / (m + 1.0f);
  const float t2 = t * t;
  return e + t * (2.8853900817779268f + t2 * (0.9617966939259756f + t2 * (0.5770780163555854f + t2 * 0.4121985831111324f)));
}

// Round half to even (as cv::saturate_cast / the exact renderer's convertTo)
// for 0 <= y <= 255: adding 1.5 * 2^23 leaves no fraction bits.
MAV_STAGE float round_even(float y) { return (y + 12582912.0f) - 12582912.0f; }

// Row stages, each a plain loop over pointers so that the vectoriser takes it.

// Mip level of each pixel from its footprint: the larger distance to the
// right neighbour's floor point (the left one's on the last column) and the
// lower (or upper) row's; a neighbour that misses the floor is NaN and does
// not count, as in the exact renderer.
MAV_STAGE void footprint_levels(const float* x, const float* y, const float* xn, const float* yn, int w, float inv_texel2,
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
MAV_STAGE void noise_row(std::uint32_t* lanes, int chunks, float scale, float* out) {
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
MAV_STAGE void expose_row(const float* radiance, const float* noise, const float* vig_u, float vig_v, float gain,
                float vignetting, int w, std::uint8_t* dst) {
  for (int u = 0; u < w; ++u) {
    float g = radiance[u] * gain * (1.0f - vignetting * (vig_u[u] + vig_v)) + noise[u];
    g = std::min(std::max(g, 0.0f), 255.0f);
    dst[u] = static_cast<std::uint8_t>(static_cast<int>(round_even(g)));
  }
}

// The texture layout: every level in tiles of 4 x 4 texels (64 bytes, one
// cache line), rows of tiles as wide as level 0's, level l starting at tile
// row (h0 - h0 / 2^l) / 2 + l (rounded down: enough room for the levels
// before it), so that the per-pixel pass computes a texel's place instead
// of looking it up. A tile keeps a 2 x 2 tap and its neighbours' in one line,
// in whatever direction the rows of pixels cross the texture.
constexpr int kTile = 4;

struct Layout {
  float w0, h0;          // level 0's size in texels
  int tile_row_shift;    // log2 of the floats per row of tiles (a power of two)
  float inv_texel;       // level 0 texels per metre
};

// The four texels of a bilinear tap at level l and its fractions: shifts,
// masks and adds (the level's size comes from 2^-l in float, as SSE2 has no
// per-lane shift).
struct LevelTap {
  std::int32_t i00, i10, i01, i11;
  float au, av;
};

MAV_STAGE LevelTap level_tap(float x, float y, std::int32_t l, const Layout& g) {
  const float p = std::bit_cast<float>(static_cast<std::uint32_t>(127 - l) << 23);  // 2^-l
  const float s = g.inv_texel * p;
  // Texel centres at integer + 0.5 in texel units.
  const float u = x * s - 0.5f, v = y * s - 0.5f;
  std::int32_t iu = static_cast<std::int32_t>(u), iv = static_cast<std::int32_t>(v);
  iu -= static_cast<float>(iu) > u ? 1 : 0;  // floor
  iv -= static_cast<float>(iv) > v ? 1 : 0;
  const float hl = g.h0 * p;
  const std::int32_t mask_w = static_cast<std::int32_t>(g.w0 * p) - 1, mask_h = static_cast<std::int32_t>(hl) - 1;
  const std::int32_t first = static_cast<std::int32_t>((g.h0 - hl) * 0.5f) + l;
  const std::int32_t i0 = iu & mask_w, i1 = (iu + 1) & mask_w;
  const std::int32_t j0 = iv & mask_h, j1 = (iv + 1) & mask_h;
  const std::int32_t r0 = ((first + (j0 >> 2)) << g.tile_row_shift) + ((j0 & 3) << 2);
  const std::int32_t r1 = ((first + (j1 >> 2)) << g.tile_row_shift) + ((j1 & 3) << 2);
  const std::int32_t c0 = ((i0 >> 2) << 4) + (i0 & 3), c1 = ((i1 >> 2) << 4) + (i1 & 3);
  return {r0 + c0, r0 + c1, r1 + c0, r1 + c1, u - static_cast<float>(iu), v - static_cast<float>(iv)};
}

// For each pixel its two mip levels' texels (q0-q3 and q4-q7: upper left,
// upper right, lower left, lower right), their
// bilinear fractions and the blend between the levels.
MAV_STAGE void trilinear_taps(const float* __restrict x, const float* __restrict y, const float* __restrict lod, int w,
                    const Layout g, float max_level, std::int32_t* __restrict q0, std::int32_t* __restrict q1,
                    std::int32_t* __restrict q2, std::int32_t* __restrict q3, std::int32_t* __restrict q4,
                    std::int32_t* __restrict q5, std::int32_t* __restrict q6, std::int32_t* __restrict q7,
                    float* __restrict au0,
                    float* __restrict av0, float* __restrict au1, float* __restrict av1, float* __restrict blend) {
  const std::int32_t top = static_cast<std::int32_t>(max_level);
  const int n = w;
  for (int u = 0; u < n; ++u) {
    // A miss (NaN) becomes some in-range texel; its value is replaced later.
    const float xu = x[u] == x[u] ? x[u] : 0.0f, yu = y[u] == y[u] ? y[u] : 0.0f;
    const float l = lod[u];
    const std::int32_t l0 = static_cast<std::int32_t>(l);
    const std::int32_t l1 = l0 < top ? l0 + 1 : top;
    blend[u] = l - static_cast<float>(l0);
    const LevelTap a = level_tap(xu, yu, l0, g);
    const LevelTap b = level_tap(xu, yu, l1, g);
    q0[u] = a.i00;
    q1[u] = a.i10;
    q2[u] = a.i01;
    q3[u] = a.i11;
    q4[u] = b.i00;
    q5[u] = b.i10;
    q6[u] = b.i01;
    q7[u] = b.i11;
    au0[u] = a.au;
    av0[u] = a.av;
    au1[u] = b.au;
    av1[u] = b.av;
  }
}

// The eight texture reads, alone in a loop (a gather does not vectorise
// here), so that the blends after them can be vectorised.
MAV_STAGE void gather_taps(const float* __restrict texels, const std::int32_t* __restrict idx, int w, float* __restrict t) {
  const std::size_t n = 8 * static_cast<std::size_t>(w);
#pragma GCC unroll 8
  for (std::size_t k = 0; k < n; ++k) t[k] = texels[idx[k]];
}

// Bilinear in each level, then the blend; a pixel that misses the floor gets `sky`.
MAV_STAGE void blend_taps(const float* __restrict t, const float* __restrict au0, const float* __restrict av0,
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
MAV_STAGE int count_misses(const float* x, int w) {
  int n = 0;
  for (int u = 0; u < w; ++u) n += x[u] == x[u] ? 0 : 1;
  return n;
}

// Floor points of one row of rays into (x, y); NaN where the ray misses.
MAV_STAGE void floor_points(const float* __restrict rx, const float* __restrict ry, int w, float cx, float cy, float h,
                            const float* R, float down, float far, float* __restrict x, float* __restrict y) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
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

// Everything one frame needs: the pose's numbers, the precomputed rays and
// texture, and the scratch rows (all sized at construction).
struct FrameJob {
  int w, h;
  float R[9];
  float cx, cy, height;
  float down, far;                 // a ray meets the floor when its dz < down; coordinates clamped to +-far
  const float* ray_x;
  const float* ray_y;
  const float* texels;
  Layout layout;
  float inv_texel2, max_level, sky;
  float gain, vignetting, noise_scale, cv, inv_rc2;
  bool noisy;
  const float* vig_u;
  std::uint32_t* lanes;
  int noise_chunks;
  float* rows_x[3];
  float* rows_y[3];
  float* lod;
  std::int32_t* idx;
  float* taps;
  float *au0, *av0, *au1, *av1, *blend, *radiance, *noise;
  std::uint8_t* out;
  std::size_t stride;
};

// The frame, row by row; returns the pixels that see no floor.
MAV_STAGE std::uint64_t frame_rows(FrameJob& f) {
  const int w = f.w, hgt = f.h;
  const std::size_t uw = static_cast<std::size_t>(w);
  float** rows_x = f.rows_x;
  float** rows_y = f.rows_y;
  auto points = [&f, w](int v, float* x, float* y) {
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(w);
    floor_points(f.ray_x + row, f.ray_y + row, w, f.cx, f.cy, f.height, f.R, f.down, f.far, x, y);
  };
  // rows_*[0]: row v - 1, [1]: row v, [2]: row v + 1.
  points(0, rows_x[1], rows_y[1]);
  std::uint64_t misses = 0;
  for (int v = 0; v < hgt; ++v) {
    if (v + 1 < hgt) points(v + 1, rows_x[2], rows_y[2]);
    const float* x = rows_x[1];
    const float* y = rows_y[1];
    // The lower neighbour, or the upper one on the last row (as the exact renderer).
    const float* xn = v + 1 < hgt ? rows_x[2] : rows_x[0];
    const float* yn = v + 1 < hgt ? rows_y[2] : rows_y[0];

    footprint_levels(x, y, xn, yn, w, f.inv_texel2, f.max_level, f.lod);
    std::int32_t* q = f.idx;
    trilinear_taps(x, y, f.lod, w, f.layout, f.max_level, q, q + uw, q + 2 * uw, q + 3 * uw, q + 4 * uw, q + 5 * uw,
                   q + 6 * uw, q + 7 * uw, f.au0, f.av0, f.au1, f.av1, f.blend);
    gather_taps(f.texels, f.idx, w, f.taps);
    blend_taps(f.taps, f.au0, f.av0, f.au1, f.av1, f.blend, x, w, f.sky, f.radiance);
    misses += static_cast<std::uint64_t>(count_misses(x, w));

    if (f.noisy) {
      noise_row(f.lanes, f.noise_chunks, f.noise_scale, f.noise);
    } else {
      std::fill(f.noise, f.noise + f.noise_chunks * kLanes, 0.0f);
    }
    const float dv = static_cast<float>(v) - f.cv;
    expose_row(f.radiance, f.noise, f.vig_u, dv * dv * f.inv_rc2, f.gain, f.vignetting, w,
               f.out + static_cast<std::size_t>(v) * f.stride);

    // Rotate the rows: v becomes v - 1, v + 1 becomes v.
    std::swap(rows_x[0], rows_x[1]);
    std::swap(rows_y[0], rows_y[1]);
    std::swap(rows_x[1], rows_x[2]);
    std::swap(rows_y[1], rows_y[2]);
  }
  return misses;
}

// The same loop compiled twice: for the baseline instruction set (SSE2 on
// x86-64, the -march of the build elsewhere) and, on x86-64, for AVX2
// (eight lanes, per-lane shifts), chosen at construction by what the CPU
// has. Without FMA in either (the floats are multiplied and added as
// written), the two give the same bytes.
[[gnu::noinline]] std::uint64_t frame_rows_baseline(FrameJob& f) { return frame_rows(f); }

#if defined(__x86_64__) && defined(__GNUC__)
#define MAV_HAVE_AVX2_PATH 1
[[gnu::noinline, gnu::target("avx2")]] std::uint64_t frame_rows_avx2(FrameJob& f) { return frame_rows(f); }
#endif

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

  // Texture: the tiled layout of level_tap.
  const double texel = tex_->metres_per_texel();
  const int w0 = tex_->mip(0).cols, h0 = tex_->mip(0).rows;
  const int tiles_x = (w0 + kTile - 1) / kTile;
  tile_row_ = tiles_x * kTile * kTile;  // the width is a power of two (FloorTexture crops it)
  tile_row_shift_ = 0;
  while ((1 << tile_row_shift_) < tile_row_) ++tile_row_shift_;
  CV_Assert((1 << tile_row_shift_) == tile_row_);
  int tile_rows = 0;
  for (int l = 0; l < tex_->levels(); ++l) {
    const cv::Mat& m = tex_->mip(l);
    const int first = (h0 - m.rows) / 2 + l;
    CV_Assert(m.type() == CV_32F && m.cols == (w0 >> l) && m.rows == (h0 >> l) && first >= tile_rows);
    tile_rows = first + (m.rows + kTile - 1) / kTile;
  }
  if (static_cast<double>(tile_rows) * tile_row_ > 2147483647.0) {
    throw std::invalid_argument("FastFloorRenderer: texture too large for 32-bit texel indices");
  }
  texels_.assign(static_cast<std::size_t>(tile_rows) * static_cast<std::size_t>(tile_row_), 0.0f);
  for (int l = 0; l < tex_->levels(); ++l) {
    const cv::Mat& m = tex_->mip(l);
    const std::size_t first = static_cast<std::size_t>((h0 - m.rows) / 2 + l);
    for (int j = 0; j < m.rows; ++j)
      for (int i = 0; i < m.cols; ++i) {
        const std::size_t at = (first + static_cast<std::size_t>(j / kTile)) * static_cast<std::size_t>(tile_row_) +
                               static_cast<std::size_t>(i / kTile * kTile * kTile + j % kTile * kTile + i % kTile);
        texels_[at] = m.at<float>(j, i);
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
  idx_.resize(8 * static_cast<std::size_t>(w));
  texture_taps_.resize(8 * static_cast<std::size_t>(w));
  for (auto* t : {&au0_, &av0_, &au1_, &av1_, &blend_}) t->resize(static_cast<std::size_t>(w));
  radiance_.resize(static_cast<std::size_t>(w));
  noise_.resize(static_cast<std::size_t>((w + kLanes - 1) / kLanes * kLanes));
  lanes_.resize(kLanes);
#ifdef MAV_HAVE_AVX2_PATH
  avx2_ = __builtin_cpu_supports("avx2") != 0;
#endif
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
    kit::SplitMix64 seeds(fx.noise_seed);
    for (int i = 0; i < kLanes; ++i) {
      const auto x = static_cast<std::uint32_t>(seeds.next() >> 32);
      lanes_[static_cast<std::size_t>(i)] = x != 0 ? x : 0x9e3779b9U;
    }
  }

  FrameJob f{};
  f.w = w;
  f.h = hgt;
  std::copy(R, R + 9, f.R);
  f.cx = cx;
  f.cy = cy;
  f.height = h;
  // A ray meets the floor when it points down (the exact renderer's -1e-9).
  f.down = above_floor ? -1e-9f : -std::numeric_limits<float>::infinity();
  f.far = far_;
  f.ray_x = ray_x_.data();
  f.ray_y = ray_y_.data();
  f.texels = texels_.data();
  f.layout = Layout{w0_, h0_, tile_row_shift_, inv_texel_};
  f.inv_texel2 = inv_texel2_;
  f.max_level = max_level_;
  f.sky = no_floor_;
  f.gain = gain;
  f.vignetting = vig;
  f.noise_scale = noise_scale;
  f.cv = static_cast<float>(cam_.cv);
  f.inv_rc2 = inv_rc2_;
  f.noisy = noisy;
  f.vig_u = vig_u_.data();
  f.lanes = lanes_.data();
  f.noise_chunks = static_cast<int>(noise_.size()) / kLanes;
  for (int i = 0; i < 3; ++i) {
    f.rows_x[i] = px_[i].data();
    f.rows_y[i] = py_[i].data();
  }
  f.lod = lod_.data();
  f.idx = idx_.data();
  f.taps = texture_taps_.data();
  f.au0 = au0_.data();
  f.av0 = av0_.data();
  f.au1 = au1_.data();
  f.av1 = av1_.data();
  f.blend = blend_.data();
  f.radiance = radiance_.data();
  f.noise = noise_.data();
  f.out = out.data();
  f.stride = stride;
#ifdef MAV_HAVE_AVX2_PATH
  const std::uint64_t misses = avx2_ ? frame_rows_avx2(f) : frame_rows_baseline(f);
#else
  const std::uint64_t misses = frame_rows_baseline(f);
#endif
  stats_.no_floor_pixels = misses;
  ++stats_.frames;
  return true;
}

}  // namespace hal::sim::camera
