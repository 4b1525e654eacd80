#include "estimation/vo/grid_feature_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace estimation::vo {

GridFeatureTracker::GridFeatureTracker(const FeatureConfig& features, const TrackerConfig& tracker,
                                       int width, int height)
    : cfg_(features), trk_(tracker), width_(width), height_(height) {
  cfg_.grid_cols = std::max(1, cfg_.grid_cols);
  cfg_.grid_rows = std::max(1, cfg_.grid_rows);
  cfg_.max_features = std::max(4, cfg_.max_features);
  const int w = std::max(3, trk_.window_px | 1);
  win_ = cv::Size(w, w);
  trk_.levels = std::clamp(trk_.levels, 0, 6);
  const std::size_t cap = static_cast<std::size_t>(cfg_.max_features) * 2 + 64;
  for (auto* v : {&points_, &next_, &back_, &matched_prev_, &matched_cur_, &corners_}) v->reserve(cap);
  status_.reserve(cap);
  back_status_.reserve(cap);
  err_.reserve(cap);
  back_err_.reserve(cap);
  cell_counts_.assign(static_cast<std::size_t>(cell_count()), 0);
}

void GridFeatureTracker::reset() {
  points_.clear();
  matched_prev_.clear();
  matched_cur_.clear();
  have_prev_ = false;
}

bool GridFeatureTracker::inside(const cv::Point2f& p) const {
  const float b = static_cast<float>(cfg_.border_px);
  return std::isfinite(p.x) && std::isfinite(p.y) && p.x >= b && p.y >= b &&
         p.x <= static_cast<float>(width_ - 1) - b && p.y <= static_cast<float>(height_ - 1) - b;
}

int GridFeatureTracker::cell_of(const cv::Point2f& p) const {
  const int cx = std::clamp(static_cast<int>(p.x * static_cast<float>(cfg_.grid_cols) / static_cast<float>(width_)), 0,
                            cfg_.grid_cols - 1);
  const int cy = std::clamp(static_cast<int>(p.y * static_cast<float>(cfg_.grid_rows) / static_cast<float>(height_)), 0,
                            cfg_.grid_rows - 1);
  return cy * cfg_.grid_cols + cx;
}

int GridFeatureTracker::track(const cv::Mat& image) {
  image_ = image;
  matched_prev_.clear();
  matched_cur_.clear();
  cv::buildOpticalFlowPyramid(image, pyr_cur_, win_, trk_.levels, true);
  if (!have_prev_ || points_.empty()) return 0;
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                              std::max(1, trk_.max_iterations), trk_.epsilon_px);
  cv::calcOpticalFlowPyrLK(pyr_prev_, pyr_cur_, points_, next_, status_, err_, win_, trk_.levels,
                           crit, 0, trk_.min_eigen_threshold);
  const bool fb = trk_.forward_backward;
  if (fb) {
    back_ = points_;  // initial guess for the way back: where they started
    cv::calcOpticalFlowPyrLK(pyr_cur_, pyr_prev_, next_, back_, back_status_, back_err_, win_,
                             trk_.levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW,
                             trk_.min_eigen_threshold);
  }
  const double fb2 = trk_.max_forward_backward_px * trk_.max_forward_backward_px;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!status_[i] || !inside(next_[i])) continue;
    if (!(static_cast<double>(err_[i]) <= trk_.max_klt_error)) continue;
    if (fb) {
      if (!back_status_[i]) continue;
      const double dx = static_cast<double>(back_[i].x - points_[i].x);
      const double dy = static_cast<double>(back_[i].y - points_[i].y);
      if (dx * dx + dy * dy > fb2) continue;
    }
    matched_prev_.push_back(points_[i]);
    matched_cur_.push_back(next_[i]);
  }
  return static_cast<int>(matched_cur_.size());
}

int GridFeatureTracker::detect_full(const cv::Mat& image) {
  const int b = cfg_.border_px;
  const cv::Rect roi(b, b, width_ - 2 * b, height_ - 2 * b);
  if (roi.width < 8 || roi.height < 8) return 0;
  cv::goodFeaturesToTrack(image(roi), corners_, cfg_.max_features, cfg_.quality_level,
                          cfg_.min_distance_px, cv::noArray(), cfg_.block_size);
  for (const auto& c : corners_) points_.emplace_back(c.x + static_cast<float>(b), c.y + static_cast<float>(b));
  return static_cast<int>(corners_.size());
}

int GridFeatureTracker::detect_in_cells(const cv::Mat& image) {
  const int ncell = cell_count();
  const int per_cell = std::max(1, (cfg_.max_features + ncell - 1) / ncell);
  const float min_d2 = static_cast<float>(cfg_.min_distance_px * cfg_.min_distance_px);
  const std::size_t kept = points_.size();
  int added = 0;
  for (int cy = 0; cy < cfg_.grid_rows; ++cy) {
    for (int cx = 0; cx < cfg_.grid_cols; ++cx) {
      const int cell = cy * cfg_.grid_cols + cx;
      const int have = cell_counts_[static_cast<std::size_t>(cell)];
      if (have >= per_cell) continue;
      int x0 = cx * width_ / cfg_.grid_cols, x1 = (cx + 1) * width_ / cfg_.grid_cols;
      int y0 = cy * height_ / cfg_.grid_rows, y1 = (cy + 1) * height_ / cfg_.grid_rows;
      x0 = std::max(x0, cfg_.border_px);
      y0 = std::max(y0, cfg_.border_px);
      x1 = std::min(x1, width_ - cfg_.border_px);
      y1 = std::min(y1, height_ - cfg_.border_px);
      if (x1 - x0 < 8 || y1 - y0 < 8) continue;
      const cv::Rect roi(x0, y0, x1 - x0, y1 - y0);
      // A few spare corners, since some may sit on features already tracked.
      cv::goodFeaturesToTrack(image(roi), corners_, per_cell - have + 2, cfg_.quality_level,
                              cfg_.min_distance_px, cv::noArray(), cfg_.block_size);
      int room = std::min(per_cell - have, cfg_.max_features - static_cast<int>(points_.size()));
      for (const auto& c0 : corners_) {
        if (room <= 0) break;
        const cv::Point2f c(c0.x + static_cast<float>(x0), c0.y + static_cast<float>(y0));
        bool clear = true;
        for (std::size_t k = 0; k < kept && clear; ++k) {
          const cv::Point2f d = points_[k] - c;
          clear = d.x * d.x + d.y * d.y >= min_d2;
        }
        if (!clear) continue;
        points_.push_back(c);
        --room;
        ++added;
      }
    }
  }
  return added;
}

int GridFeatureTracker::end_frame(std::span<const std::uint8_t> keep) {
  int detected = 0;
  if (cfg_.redetect == RedetectPolicy::every_frame) {
    points_.clear();
    std::fill(cell_counts_.begin(), cell_counts_.end(), 0);
    if (!image_.empty()) detected = detect_full(image_);
  } else {
    points_.clear();
    for (std::size_t i = 0; i < matched_cur_.size(); ++i)
      if (keep.empty() || (i < keep.size() && keep[i])) points_.push_back(matched_cur_[i]);
    std::fill(cell_counts_.begin(), cell_counts_.end(), 0);
    for (const auto& p : points_) ++cell_counts_[static_cast<std::size_t>(cell_of(p))];
    const bool sparse = coverage() < cfg_.redetect_cell_fraction ||
                        static_cast<int>(points_.size()) < (cfg_.max_features * 2) / 3;
    if (sparse && !image_.empty()) detected = detect_in_cells(image_);
  }
  std::fill(cell_counts_.begin(), cell_counts_.end(), 0);
  for (const auto& p : points_) ++cell_counts_[static_cast<std::size_t>(cell_of(p))];
  std::swap(pyr_prev_, pyr_cur_);
  have_prev_ = !pyr_prev_.empty();
  image_ = cv::Mat();
  return detected;
}

double GridFeatureTracker::coverage() const {
  int filled = 0;
  for (int c : cell_counts_) filled += c > 0 ? 1 : 0;
  return static_cast<double>(filled) / static_cast<double>(cell_count());
}

}  // namespace estimation::vo
