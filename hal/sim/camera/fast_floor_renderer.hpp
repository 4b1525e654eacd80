#pragma once
// The ground camera's frame in the simulation loop: the same picture as
// FloorRenderer (pinhole + radial-tangential distortion over the textured
// floor z = 0, trilinear mip sampling at each pixel's floor footprint), made
// 6-7x faster (docs/benchmarks.md) for rendering at 20 Hz inside a lockstep
// simulation that runs many times real time.
//
// What is done once, at construction: each pixel centre's ray through the
// inverse distortion (the exact renderer's undistort_pixel), stored as floats,
// and the texture's mip pyramid (FloorTexture's own levels) copied into
// tiles of 4 x 4 float texels (one cache line), so that a bilinear tap and
// its neighbours' share a line whichever way the pixel rows cross the floor;
// a texel's place in that layout is computed, never looked up.
//
// What is done per frame, row by row, with scratch sized at construction (no
// heap allocation): each ray rotated into the world and scaled to the floor
// (a few multiply-adds and one division), the pixel's footprint as the
// distance to its right and lower neighbours' floor points (as the exact
// renderer measures it), the mip level from it (a cheap log2), the trilinear
// lookup (the eight texel addresses in one pass, the reads in a second, the
// blends in a third), then gain, vignetting and noise, rounded into a
// caller-owned 8-bit grey buffer with any stride (a V4L2 emulator buffer
// takes it directly). Everything but the texel reads is a plain loop the
// compiler vectorises (SSE2 on the host, SSSE3 on -march=bonnell, and AVX2
// where the x86-64 CPU has it: the same loops compiled twice, the same
// bytes either way); all in float.
//
// Trilinear rather than bilinear at one level: a single level per frame would
// alias the far side of a tilted view or blur the near side, and a level
// chosen per pixel without blending puts visible seams where it steps; the
// blend costs four more taps and keeps the output within a grey level of the
// exact renderer's, so the datasets and the loop see the same floor.
//
// Differences from FloorRenderer, by design:
// - one pose per frame (no motion blur);
// - the noise is not the exact renderer's mt19937 + normal sequence: a sum of
//   four 16-bit uniforms (Irwin-Hall, the Gaussian's variance, tails cut at
//   3.5 sigma) from xorshift32 lanes seeded by splitmix64 from the frame's
//   `noise_seed` (hal/kit/random.hpp): same seed, same bytes.
// - coordinates in float, relative to the camera reduced modulo the tile, so
//   a grey level can round the other way on a small fraction of pixels.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "hal/sim/camera/floor_renderer.hpp"

namespace hal::sim::camera {

struct FastFloorRendererStats {
  std::uint64_t frames = 0;           // frames rendered
  std::uint64_t rejected = 0;         // render calls refused (buffer too small or stride below the width)
  std::uint64_t no_floor_pixels = 0;  // in the last frame: pixels whose ray meets no floor
};

class FastFloorRenderer {
 public:
  // Radiance (grey level before the sensor effects) of a pixel whose ray
  // meets no floor (above the horizon, camera under the floor): 0, as the
  // exact renderer gives, unless set here.
  FastFloorRenderer(const PinholeRadtan& camera, std::shared_ptr<const FloorTexture> texture,
                    float no_floor_radiance = 0.0f);

  // Renders the view from T_WC (camera pose in W, OpenCV camera frame) into
  // `out`: height rows of `stride` bytes, the first `width` of each written.
  // Returns false, writing nothing and counting it, if the buffer cannot hold
  // the image or stride < width.
  bool render(const Eigen::Isometry3d& T_WC, const SensorEffects& effects, std::span<std::uint8_t> out,
              std::size_t stride);

  const PinholeRadtan& camera() const { return cam_; }
  const FastFloorRendererStats& stats() const { return stats_; }

  // Whether frames are rendered by the loops compiled for AVX2 (x86-64 CPUs
  // that have it, chosen at construction) rather than the build's baseline
  // instruction set. Both give the same bytes; use_baseline() forces the
  // baseline loops (to compare them, or to time them).
  bool uses_avx2() const { return avx2_; }
  void use_baseline() { avx2_ = false; }

 private:

  PinholeRadtan cam_;
  std::shared_ptr<const FloorTexture> tex_;
  float no_floor_;
  double period_x_ = 0.0, period_y_ = 0.0;  // metres after which the texture repeats
  float inv_texel2_ = 0.0f;                 // 1 / texel^2 at level 0
  float far_ = 0.0f;                        // |floor coordinate| bound (m) that keeps texel indices in int
  float max_level_ = 0.0f;
  std::vector<float> texels_;                // every level, in tiles of 4 x 4 texels
  int tile_row_ = 0;                         // floats per row of tiles
  int tile_row_shift_ = 0;                   // its log2
  float w0_ = 0.0f, h0_ = 0.0f;              // level 0's size in texels
  float inv_texel_ = 0.0f;                   // level 0 texels per metre
  std::vector<float> ray_x_, ray_y_;         // undistorted normalised coordinates per pixel
  std::vector<float> vig_u_;                 // (u - cu)^2 / r_corner^2 per column
  float inv_rc2_ = 0.0f;
  // Per-frame scratch, sized once.
  std::vector<float> px_[3], py_[3];         // floor points of three consecutive rows
  std::vector<float> lod_, radiance_, noise_;
  std::vector<std::int32_t> idx_;            // the eight texels of each pixel, tap by tap
  std::vector<float> au0_, av0_, au1_, av1_, blend_;
  std::vector<float> texture_taps_;          // the eight texels of each pixel, tap by tap
  std::vector<std::uint32_t> lanes_;         // noise generator state
  bool avx2_ = false;
  FastFloorRendererStats stats_;
};

}  // namespace hal::sim::camera
