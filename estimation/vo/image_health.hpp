#pragma once
// Cheap whole-frame checks before any tracking: is there light, and is there
// structure to track above the sensor noise? Computed on a sparse set of
// sites (a few percent of the pixels), with no allocation.
//
// Texture is measured where the tracker looks: on means of block x block
// pixels (one block = 2x2 pixels of the image the tracker works on, and
// twice that), as the
// second difference of three neighbouring block means, across and down. The
// averaging takes most of the pixel noise out (its variance falls by
// block^2), the second difference takes out what is smooth over the image
// (vignetting, a slow shading, an exposure gradient), which no tracker can
// lock onto. What noise is left is estimated from the image itself
// (Immerkaer's operator, median-based so that edges barely count) and
// subtracted, so a noisy flat floor reads ~0 and a textured one reads its
// structure's amplitude whatever its brightness.
#include <opencv2/core.hpp>

namespace estimation::vo {

struct ImageStats {
  double mean_intensity = 0.0;  // grey levels
  // RMS of the block second differences with the noise's share taken out,
  // grey levels (0 on a flat or smooth frame, with or without noise).
  double texture = 0.0;
  // Pixel noise sigma estimated from the frame, grey levels.
  double noise = 0.0;
  // texture over the RMS the noise alone gives the same measure (with the
  // noise floored at kMinNoiseSigma, so a noise-free frame is not infinite).
  double texture_snr = 0.0;
};

// Noise assumed at least this (8-bit quantisation and a little more), grey levels.
inline constexpr double kMinNoiseSigma = 0.5;

// block: block side in pixels (>= 1); step: site spacing in pixels (at least
// 6 * block; 0: 9 * block, 260 sites on 752x480 with block 4). Texture is
// measured at two scales, blocks of `block` and of 2 * block pixels, and the
// one with the better ratio to the noise is reported.
ImageStats image_stats(const cv::Mat& grey8, int block = 4, int step = 0);

// Pixel noise sigma of an 8-bit image by Immerkaer's mask
// [1 -2 1; -2 4 -2; 1 -2 1] (blind to planes and to straight edges along the
// axes), from the median of its absolute response on a lattice of `step`
// pixels. Grey levels.
double estimate_noise_sigma(const cv::Mat& grey8, int step = 8);

}  // namespace estimation::vo
