#include "estimation/vo/grid_feature_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace estimation::vo {

namespace {
// Mean grey level of an 8-bit image (an exact integer sum: the same on every target).
double mean_grey(const cv::Mat& img) {
  // cv::sum adds the bytes in integers (SIMD) before the double: the exact
  // integer sum, as a plain loop gives, for a twentieth of its instructions.
  const double n = static_cast<double>(img.rows) * static_cast<double>(img.cols);
  return n > 0.0 ? cv::sum(img)[0] / n : 0.0;
}
}  // namespace

GridFeatureTracker::GridFeatureTracker(const FeatureConfig& features, const TrackerConfig& tracker,
                                       int width, int height)
    : cfg_(features),
      trk_(tracker),
      scale_(tracker.half_resolution && width >= tracker.half_resolution_min_width ? 2 : 1),
      width_(width / scale_),
      height_(height / scale_) {
  cfg_.grid_cols = std::max(1, cfg_.grid_cols);
  cfg_.grid_rows = std::max(1, cfg_.grid_rows);
  cfg_.max_features = std::max(4, cfg_.max_features);
  border_ = std::max(2, cfg_.border_px / scale_);
  min_distance_ = cfg_.min_distance_px / scale_;
  const int w = std::max(3, trk_.window_px | 1);
  win_ = cv::Size(w, w);
  trk_.levels = std::clamp(trk_.levels, 0, 6);
  const std::size_t cap = static_cast<std::size_t>(cfg_.max_features) * 2 + 64;
  for (auto* v : {&points_, &points_full_, &next_, &back_, &matched_prev_, &matched_cur_,
                  &matched_cur_tracked_, &corners_})
    v->reserve(cap);
  status_.reserve(cap);
  back_status_.reserve(cap);
  err_.reserve(cap);
  back_err_.reserve(cap);
  cell_counts_.assign(static_cast<std::size_t>(cell_count()), 0);
}

void GridFeatureTracker::reset() {
  points_.clear();
  points_full_.clear();
  matched_prev_.clear();
  matched_cur_.clear();
  matched_cur_tracked_.clear();
  std::fill(cell_counts_.begin(), cell_counts_.end(), 0);
  have_prev_ = false;
  pyr_prev_levels_ = pyr_cur_levels_ = -1;
}

void GridFeatureTracker::ensure_levels(std::vector<cv::Mat>& pyr, int& built, const cv::Mat& src, int levels) {
  if (built >= levels) return;
  // Each level (and its derivatives) is computed from the one below whatever
  // the number asked for, so a pyramid built in two steps equals one built at once.
  cv::buildOpticalFlowPyramid(src, pyr, win_, levels, true);
  built = levels;
}

// 2x2 averaging puts the centre of halved pixel u at full pixel 2u + 0.5.
cv::Point2f GridFeatureTracker::to_full(const cv::Point2f& p) const {
  if (scale_ == 1) return p;
  return {2.0f * p.x + 0.5f, 2.0f * p.y + 0.5f};
}

cv::Point2f GridFeatureTracker::to_tracked(const cv::Point2f& p) const {
  if (scale_ == 1) return p;
  return {0.5f * (p.x - 0.5f), 0.5f * (p.y - 0.5f)};
}

bool GridFeatureTracker::inside(const cv::Point2f& p) const {
  const float b = static_cast<float>(border_);
  return std::isfinite(p.x) && std::isfinite(p.y) && p.x >= b && p.y >= b &&
         p.x <= static_cast<float>(width_ - 1) - b && p.y <= static_cast<float>(height_ - 1) - b;
}

int GridFeatureTracker::cell_of_tracked(const cv::Point2f& p) const {
  const int cx = std::clamp(
      static_cast<int>(p.x * static_cast<float>(cfg_.grid_cols) / static_cast<float>(width_)), 0,
      cfg_.grid_cols - 1);
  const int cy = std::clamp(
      static_cast<int>(p.y * static_cast<float>(cfg_.grid_rows) / static_cast<float>(height_)), 0,
      cfg_.grid_rows - 1);
  return cy * cfg_.grid_cols + cx;
}

int GridFeatureTracker::cell_of(const cv::Point2f& p) const { return cell_of_tracked(to_tracked(p)); }

int GridFeatureTracker::track(const cv::Mat& image, std::span<const cv::Point2f> predicted,
                              int predicted_levels) {
  // This frame's buffers: the previous frame's (the other slot) stay as they
  // are, its pyramid's upper levels may still be built from them.
  cv::Mat& half = half_[slot_];
  cv::Mat& gain = gain_[slot_];
  if (scale_ == 2) {
    cv::resize(image, half, cv::Size(width_, height_), 0.0, 0.0, cv::INTER_AREA);
    image_ = half;
  } else {
    image_ = image;
  }
  last_gain_ = 1.0;
  if (trk_.compensate_exposure) {
    cur_mean_ = mean_grey(image_);
    if (have_prev_ && prev_mean_ > 1.0 && cur_mean_ > 1.0) {
      const double g = prev_mean_ / cur_mean_;
      if (std::abs(g - 1.0) > trk_.exposure_threshold) {
        image_.convertTo(gain, CV_8U, g);
        image_ = gain;
        cur_mean_ *= g;
        last_gain_ = g;
      }
    }
  }
  matched_prev_.clear();
  matched_cur_.clear();
  matched_cur_tracked_.clear();
  // The caller's image may change after this call: only that one is copied.
  if (image_.data == image.data) {
    image.copyTo(own_[slot_]);
    src_cur_ = own_[slot_];
  } else {
    src_cur_ = image_;
  }
  pyr_cur_levels_ = -1;
  const bool use_prediction = !predicted.empty() && predicted.size() == points_.size();
  int levels = trk_.levels;
  if (use_prediction && predicted_levels >= 0) levels = std::min(levels, predicted_levels);
  // Level 0 at least: the next frame tracks from it.
  ensure_levels(pyr_cur_, pyr_cur_levels_, src_cur_, 0);
  if (!have_prev_ || points_.empty()) return 0;
  int n = run_lk(predicted, use_prediction, levels);
  // A poor prediction (a sudden change of motion): search again over all levels.
  if (use_prediction && levels < trk_.levels && 2 * n < static_cast<int>(points_.size()))
    n = run_lk(predicted, true, trk_.levels);
  return n;
}

int GridFeatureTracker::run_lk(std::span<const cv::Point2f> predicted, bool use_prediction,
                               int levels) {
  matched_prev_.clear();
  matched_cur_.clear();
  matched_cur_tracked_.clear();
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                              std::max(1, trk_.max_iterations), trk_.epsilon_px);
  ensure_levels(pyr_prev_, pyr_prev_levels_, src_prev_, levels);
  ensure_levels(pyr_cur_, pyr_cur_levels_, src_cur_, levels);
  int flags = 0;
  if (use_prediction) {
    next_.clear();
    for (const auto& p : predicted) next_.push_back(to_tracked(p));
    flags = cv::OPTFLOW_USE_INITIAL_FLOW;
  }
  cv::calcOpticalFlowPyrLK(pyr_prev_, pyr_cur_, points_, next_, status_, err_, win_, levels, crit,
                           flags, trk_.min_eigen_threshold);
  const bool fb = trk_.forward_backward;
  if (fb) {
    back_ = points_;  // initial guess for the way back: where they started
    cv::calcOpticalFlowPyrLK(pyr_cur_, pyr_prev_, next_, back_, back_status_, back_err_, win_,
                             levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW, trk_.min_eigen_threshold);
  }
  const double fb_t = trk_.max_forward_backward_px / scale_;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!status_[i] || !inside(next_[i])) continue;
    if (!(static_cast<double>(err_[i]) <= trk_.max_klt_error)) continue;
    if (fb) {
      if (!back_status_[i]) continue;
      const double dx = static_cast<double>(back_[i].x - points_[i].x);
      const double dy = static_cast<double>(back_[i].y - points_[i].y);
      if (dx * dx + dy * dy > fb_t * fb_t) continue;
    }
    matched_prev_.push_back(points_full_[i]);
    matched_cur_.push_back(to_full(next_[i]));
    matched_cur_tracked_.push_back(next_[i]);
  }
  return static_cast<int>(matched_cur_.size());
}

int GridFeatureTracker::detect_full(const cv::Mat& image) {
  const int b = border_;
  const cv::Rect roi(b, b, width_ - 2 * b, height_ - 2 * b);
  if (roi.width < 8 || roi.height < 8) return 0;
  cv::goodFeaturesToTrack(image(roi), corners_, cfg_.max_features, cfg_.quality_level,
                          min_distance_, cv::noArray(), cfg_.block_size);
  for (const auto& c : corners_)
    points_.emplace_back(c.x + static_cast<float>(b), c.y + static_cast<float>(b));
  return static_cast<int>(corners_.size());
}

int GridFeatureTracker::detect_in_cells(const cv::Mat& image) {
  const int ncell = cell_count();
  const int per_cell = std::max(1, (cfg_.max_features + ncell - 1) / ncell);
  const float min_d2 = static_cast<float>(min_distance_ * min_distance_);
  const std::size_t kept = points_.size();
  int added = 0;
  // Empty cells first, so the feature budget spreads over the whole image.
  for (int pass = 0; pass < 2; ++pass) {
    for (int cell = 0; cell < ncell; ++cell) {
      const int have = cell_counts_[static_cast<std::size_t>(cell)];
      if ((pass == 0) != (have == 0) || have >= per_cell) continue;
      const int cx = cell % cfg_.grid_cols, cy = cell / cfg_.grid_cols;
      int x0 = cx * width_ / cfg_.grid_cols, x1 = (cx + 1) * width_ / cfg_.grid_cols;
      int y0 = cy * height_ / cfg_.grid_rows, y1 = (cy + 1) * height_ / cfg_.grid_rows;
      x0 = std::max(x0, border_);
      y0 = std::max(y0, border_);
      x1 = std::min(x1, width_ - border_);
      y1 = std::min(y1, height_ - border_);
      if (x1 - x0 < 8 || y1 - y0 < 8) continue;
      int room = std::min(per_cell - have, cfg_.max_features - static_cast<int>(points_.size()));
      if (room <= 0) continue;
      const cv::Rect roi(x0, y0, x1 - x0, y1 - y0);
      // A few spare corners, since some may sit on features already tracked.
      cv::goodFeaturesToTrack(image(roi), corners_, room + 2, cfg_.quality_level, min_distance_,
                              cv::noArray(), cfg_.block_size);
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

void GridFeatureTracker::refresh_points() {
  points_full_.clear();
  for (const auto& p : points_) points_full_.push_back(to_full(p));
  std::fill(cell_counts_.begin(), cell_counts_.end(), 0);
  for (const auto& p : points_) ++cell_counts_[static_cast<std::size_t>(cell_of_tracked(p))];
}

int GridFeatureTracker::end_frame(std::span<const std::uint8_t> keep) {
  int detected = 0;
  points_.clear();
  if (cfg_.redetect == RedetectPolicy::every_frame) {
    if (!image_.empty()) detected = detect_full(image_);
  } else {
    for (std::size_t i = 0; i < matched_cur_tracked_.size(); ++i)
      if (keep.empty() || (i < keep.size() && keep[i])) points_.push_back(matched_cur_tracked_[i]);
    refresh_points();
    const bool sparse = coverage() < cfg_.redetect_cell_fraction ||
                        static_cast<int>(points_.size()) < (cfg_.max_features * 2) / 3;
    if (sparse && !image_.empty()) detected = detect_in_cells(image_);
  }
  refresh_points();
  prev_mean_ = cur_mean_;
  std::swap(pyr_prev_, pyr_cur_);
  std::swap(pyr_prev_levels_, pyr_cur_levels_);
  std::swap(src_prev_, src_cur_);
  slot_ ^= 1;
  have_prev_ = pyr_prev_levels_ >= 0;
  image_ = cv::Mat();
  return detected;
}

double GridFeatureTracker::coverage() const {
  int filled = 0;
  for (int c : cell_counts_) filled += c > 0 ? 1 : 0;
  return static_cast<double>(filled) / static_cast<double>(cell_count());
}

}  // namespace estimation::vo
