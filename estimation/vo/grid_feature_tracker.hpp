#pragma once
// Good-features-to-track kept spread over a grid of cells, tracked from frame
// to frame by pyramidal Lucas-Kanade. Each frame's pyramid is built once and
// reused as the next frame's previous pyramid. Lost features are replaced only
// in the cells that lack them (or, in the paper's plain policy, a fresh set
// is detected on every frame).
//
// Optionally the tracking runs on the image halved by 2x2 averaging; all
// coordinates in and out of this class are still full-image pixels.
#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "estimation/vo/ground_plane_odometer.hpp"

namespace estimation::vo {

class GridFeatureTracker {
 public:
  GridFeatureTracker(const FeatureConfig& features, const TrackerConfig& tracker, int width,
                     int height);

  // Forget the points and the previous pyramid.
  void reset();

  // Builds the frame's pyramid and tracks the previous frame's points into it.
  // `predicted` (empty, or one per point of points()) starts LK from those
  // positions, with `predicted_levels` pyramid levels instead of all.
  // Returns the number of matches (see prev_matched / cur_matched).
  int track(const cv::Mat& image, std::span<const cv::Point2f> predicted = {},
            int predicted_levels = -1);

  // Matches of the last track(): previous-frame and current-frame pixels.
  std::span<const cv::Point2f> prev_matched() const { return matched_prev_; }
  std::span<const cv::Point2f> cur_matched() const { return matched_cur_; }

  // Ends the frame: keeps the matches flagged in `keep` (size of the matches;
  // empty keeps all), detects new features where the grid lacks them, and
  // makes this frame the previous one. Returns the number newly detected.
  int end_frame(std::span<const std::uint8_t> keep);

  // Fraction of grid cells holding at least one feature to track next.
  double coverage() const;
  // Brightness gain applied to the last tracked frame (1 when none).
  double last_gain() const { return last_gain_; }
  int features_to_track() const { return static_cast<int>(points_.size()); }
  // Cell of a full-image pixel.
  int cell_of(const cv::Point2f& p) const;
  int cell_count() const { return cfg_.grid_cols * cfg_.grid_rows; }
  // The features to track next, full-image pixels.
  std::span<const cv::Point2f> points() const { return points_full_; }

 private:
  int run_lk(std::span<const cv::Point2f> predicted, bool use_prediction, int levels);
  // Builds the pyramid of `src` up to `levels` above it (with derivatives)
  // unless it already reaches that far.
  void ensure_levels(std::vector<cv::Mat>& pyr, int& built, const cv::Mat& src, int levels);
  int detect_in_cells(const cv::Mat& image);
  int detect_full(const cv::Mat& image);
  bool inside(const cv::Point2f& p) const;  // tracked-image pixels
  int cell_of_tracked(const cv::Point2f& p) const;
  cv::Point2f to_full(const cv::Point2f& p) const;
  cv::Point2f to_tracked(const cv::Point2f& p) const;
  void refresh_points();

  FeatureConfig cfg_;
  TrackerConfig trk_;
  int scale_;                 // 1, or 2 for half resolution
  int width_, height_;        // tracked image
  int border_;                // tracked-image pixels
  double min_distance_;       // tracked-image pixels
  cv::Size win_;
  // The pyramids are built only as far up as LK searches: with a motion
  // prediction that is level 0 alone (levels_with_prediction), the rest only
  // when LK searches again over all levels; so the tracked images are kept
  // to build the upper levels from.
  std::vector<cv::Mat> pyr_prev_, pyr_cur_;
  int pyr_prev_levels_ = -1, pyr_cur_levels_ = -1;  // levels above the image built (-1: none)
  cv::Mat src_prev_, src_cur_;                      // the tracked images (headers of the buffers below)
  bool have_prev_ = false;
  // Reused buffers, two of each: this frame's slot and the previous frame's.
  cv::Mat half_[2];  // the halved frame
  cv::Mat gain_[2];  // the brightness-compensated frame
  cv::Mat own_[2];   // a copy of the caller's frame when it is tracked as it is
  int slot_ = 0;
  double prev_mean_ = 0.0, cur_mean_ = 0.0;  // mean grey level after compensation
  cv::Mat image_;  // the tracked image of the current frame, for detection
  std::vector<cv::Point2f> points_;       // features on the previous frame, tracked-image pixels
  std::vector<cv::Point2f> points_full_;  // the same, full-image pixels
  std::vector<cv::Point2f> next_, back_, matched_prev_, matched_cur_, matched_cur_tracked_,
      corners_;
  std::vector<std::uint8_t> status_, back_status_;
  std::vector<float> err_, back_err_;
  std::vector<int> cell_counts_;
  double last_gain_ = 1.0;
};

}  // namespace estimation::vo
