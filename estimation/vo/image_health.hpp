#pragma once
// Cheap whole-frame checks before any tracking: is there light, and is there
// structure to track? Computed on a sparse lattice of pixels (about 1/64 of
// the frame), so the cost is negligible.
#include <opencv2/core.hpp>

namespace estimation::vo {

struct ImageStats {
  double mean_intensity = 0.0;  // grey levels
  double texture = 0.0;         // mean absolute central difference, grey levels per pixel
};

// step: lattice spacing in pixels.
ImageStats image_stats(const cv::Mat& grey8, int step = 8);

}  // namespace estimation::vo
