#include "estimation/vo/image_health.hpp"

#include <cstdint>
#include <cstdlib>

namespace estimation::vo {

ImageStats image_stats(const cv::Mat& grey8, int step) {
  ImageStats st;
  if (grey8.empty() || grey8.type() != CV_8UC1 || grey8.rows < 3 || grey8.cols < 3) return st;
  if (step < 1) step = 1;
  std::int64_t sum = 0, grad = 0, count = 0;
  for (int y = 1; y + 1 < grey8.rows; y += step) {
    const std::uint8_t* up = grey8.ptr<std::uint8_t>(y - 1);
    const std::uint8_t* row = grey8.ptr<std::uint8_t>(y);
    const std::uint8_t* down = grey8.ptr<std::uint8_t>(y + 1);
    for (int x = 1; x + 1 < grey8.cols; x += step) {
      sum += row[x];
      grad += std::abs(static_cast<int>(row[x + 1]) - static_cast<int>(row[x - 1])) +
              std::abs(static_cast<int>(down[x]) - static_cast<int>(up[x]));
      ++count;
    }
  }
  if (count == 0) return st;
  st.mean_intensity = static_cast<double>(sum) / static_cast<double>(count);
  // Central difference spans two pixels; two directions.
  st.texture = static_cast<double>(grad) / (4.0 * static_cast<double>(count));
  return st;
}

}  // namespace estimation::vo
