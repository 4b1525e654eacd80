#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "estimation/vo/grid_feature_tracker.hpp"
#include "tests/estimation/vo/synthetic_floor.hpp"

using namespace estimation::vo;

namespace {
cv::Mat textured(int w, int h, std::uint64_t seed) {
  cv::Mat t = testing::procedural_texture(512, seed);
  return t(cv::Rect(0, 0, w, h)).clone();
}
cv::Mat shifted(const cv::Mat& img, double dx, double dy) {
  cv::Mat out;
  const cv::Mat M = (cv::Mat_<double>(2, 3) << 1.0, 0.0, dx, 0.0, 1.0, dy);
  cv::warpAffine(img, out, M, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}
}  // namespace

TEST_CASE("Detection spreads features over every cell of the grid, at most the cell quota each") {
  FeatureConfig fc;
  fc.max_features = 80;  // 40 cells: 2 per cell
  TrackerConfig tc;
  GridFeatureTracker t(fc, tc, 376, 240);
  const cv::Mat img = textured(376, 240, 3);
  t.track(img);
  const int n = t.end_frame({});
  CHECK(n == 80);
  CHECK(t.coverage() == Approx(1.0));
  std::vector<int> per(static_cast<std::size_t>(t.cell_count()), 0);
  for (const auto& p : t.points()) ++per[static_cast<std::size_t>(t.cell_of(p))];
  CHECK(*std::max_element(per.begin(), per.end()) == 2);
  CHECK(*std::min_element(per.begin(), per.end()) == 2);
}

TEST_CASE("A flat part of the image gets no features, the textured part still does") {
  FeatureConfig fc;
  fc.max_features = 80;
  GridFeatureTracker t(fc, TrackerConfig{}, 376, 240);
  cv::Mat img = textured(376, 240, 4);
  img(cv::Rect(0, 0, 188, 240)).setTo(cv::Scalar(120));  // left half flat
  t.track(img);
  t.end_frame({});
  for (const auto& p : t.points()) CHECK(p.x > 180.0f);
  CHECK(t.coverage() == Approx(0.5).margin(0.13));
}

TEST_CASE("Pyramidal LK recovers a known sub-pixel shift") {
  FeatureConfig fc;
  TrackerConfig tc;
  tc.forward_backward = true;
  GridFeatureTracker t(fc, tc, 376, 240);
  const cv::Mat a = textured(376, 240, 5);
  const cv::Mat b = shifted(a, 3.3, -1.7);
  t.track(a);
  t.end_frame({});
  const int n = t.track(b);
  REQUIRE(n > 60);
  int good = 0;
  for (int i = 0; i < n; ++i) {
    const cv::Point2f d = t.cur_matched()[static_cast<std::size_t>(i)] - t.prev_matched()[static_cast<std::size_t>(i)];
    if (std::abs(d.x - 3.3f) < 0.05f && std::abs(d.y + 1.7f) < 0.05f) ++good;
  }
  CHECK(good >= n * 9 / 10);
}

TEST_CASE("On a halved 752x480 image the tracker still reports full-image pixels of a known shift") {
  FeatureConfig fc;
  TrackerConfig tc;
  tc.half_resolution = true;
  GridFeatureTracker t(fc, tc, 752, 480);
  const cv::Mat big = testing::procedural_texture(1024, 8);
  const cv::Mat a = big(cv::Rect(0, 0, 752, 480)).clone();
  const cv::Mat b = shifted(a, 5.0, -3.0);
  t.track(a);
  t.end_frame({});
  for (const auto& p : t.points()) {  // full-image coordinates, anywhere in the frame
    CHECK(p.x >= 0.0f);
    CHECK(p.x < 752.0f);
    CHECK(p.y < 480.0f);
  }
  float max_x = 0.0f;
  for (const auto& p : t.points()) max_x = std::max(max_x, p.x);
  CHECK(max_x > 600.0f);
  const int n = t.track(b);
  REQUIRE(n > 60);
  int good = 0;
  for (int i = 0; i < n; ++i) {
    const cv::Point2f d = t.cur_matched()[static_cast<std::size_t>(i)] - t.prev_matched()[static_cast<std::size_t>(i)];
    if (std::abs(d.x - 5.0f) < 0.15f && std::abs(d.y + 3.0f) < 0.15f) ++good;
  }
  CHECK(good >= n * 9 / 10);
}

TEST_CASE("Lost features are replaced only in the cells that lack them") {
  FeatureConfig fc;
  fc.max_features = 80;
  fc.redetect_cell_fraction = 1.0;  // any empty cell triggers replenishing
  GridFeatureTracker t(fc, TrackerConfig{}, 376, 240);
  const cv::Mat a = textured(376, 240, 6);
  const cv::Mat b = shifted(a, 1.0, 0.5);
  t.track(a);
  t.end_frame({});
  const int n = t.track(b);
  REQUIRE(n > 70);
  // Drop every match in cell 0 (top-left).
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 1);
  std::vector<cv::Point2f> kept;
  for (int i = 0; i < n; ++i) {
    const cv::Point2f p = t.cur_matched()[static_cast<std::size_t>(i)];
    if (t.cell_of(p) == 0) keep[static_cast<std::size_t>(i)] = 0;
    else kept.push_back(p);
  }
  std::vector<int> kept_per(static_cast<std::size_t>(t.cell_count()), 0);
  for (const auto& p : kept) ++kept_per[static_cast<std::size_t>(t.cell_of(p))];
  REQUIRE(kept_per[0] == 0);
  const int detected = t.end_frame(keep);
  CHECK(detected >= 1);
  int fresh = 0, fresh_in_cell0 = 0;
  std::size_t k = 0;
  for (const auto& p : t.points()) {
    if (k < kept.size()) {
      CHECK(p == kept[k]);  // the kept tracks come first, unchanged
      ++k;
    } else {
      // A new one: only in a cell below its quota of 2.
      CHECK(kept_per[static_cast<std::size_t>(t.cell_of(p))] < 2);
      ++fresh;
      fresh_in_cell0 += t.cell_of(p) == 0 ? 1 : 0;
    }
  }
  CHECK(k == kept.size());
  CHECK(fresh == detected);
  CHECK(fresh_in_cell0 == 2);
  CHECK(t.coverage() == Approx(1.0));
}

TEST_CASE("The paper's plain policy detects a fresh set every frame") {
  FeatureConfig fc;
  fc.redetect = RedetectPolicy::every_frame;
  fc.max_features = 100;
  GridFeatureTracker t(fc, TrackerConfig{}, 376, 240);
  const cv::Mat a = textured(376, 240, 7);
  t.track(a);
  CHECK(t.end_frame({}) == 100);
  t.track(shifted(a, 1.0, 1.0));
  CHECK(t.end_frame({}) == 100);
}
