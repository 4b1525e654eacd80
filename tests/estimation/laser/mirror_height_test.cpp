#include "estimation/laser/mirror_height.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

using namespace estimation::laser;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr TimeNs kScanPeriod = 100'000'000;

// Two sectors at the ends of a 769-step scan, deflected down and slightly
// outwards, starting 10 cm in front of and behind the body origin.
MirrorHeightConfig config() {
  MirrorHeightConfig c;
  c.sector[0] = MirrorSector{0, 40, Eigen::Vector3d(0.10, 0.05, 0.0), Eigen::Vector3d(0.1, 0.0, -1.0).normalized(), 0.03};
  c.sector[1] = MirrorSector{728, 768, Eigen::Vector3d(-0.10, 0.05, 0.0), Eigen::Vector3d(-0.1, 0.0, -1.0).normalized(), 0.03};
  return c;
}

// Ranges the sectors would read at a height over a flat floor, the floor
// `bump[k]` higher under sector k (a frame, clutter).
std::vector<float> ranges(const MirrorHeightConfig& c, double height, double roll, double pitch, double noise,
                          unsigned seed, const double bump[2] = nullptr) {
  std::vector<float> r(769, 0.0f);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, noise > 0 ? noise : 1);
  const Eigen::Matrix3d R = tilt_rotation(roll, pitch);
  for (int k = 0; k < 2; ++k) {
    const MirrorSector& s = c.sector[k];
    const Eigen::Vector3d o = R * s.origin_B, d = R * s.direction_B.normalized();
    const double floor_z = -height + (bump ? bump[k] : 0.0);
    const double along = (floor_z - o.z()) / d.z();
    for (int i = s.first_beam; i <= s.last_beam; ++i)
      r[static_cast<std::size_t>(i)] = static_cast<float>(along + s.range_offset + (noise > 0 ? n(rng) : 0.0));
  }
  return r;
}

}  // namespace

TEST_CASE("mirror height is exact on noise-free readings, tilted or not") {
  const auto c = config();
  for (const auto& [roll, pitch] : {std::pair{0.0, 0.0}, std::pair{5 * kDeg, -8 * kDeg}}) {
    MirrorHeightEstimator est(c);
    const auto r = ranges(c, 1.37, roll, pitch, 0, 1);
    const HeightEstimate h = est.process(ScanView{0, r, 0, 0}, roll, pitch);
    REQUIRE(h.valid);
    CHECK(h.sectors_used == 2);
    CHECK(h.height == Approx(1.37).margin(1e-9));
    CHECK(h.sector_height[0] == Approx(1.37).margin(1e-9));
    CHECK(h.sector_height[1] == Approx(1.37).margin(1e-9));
  }
}

TEST_CASE("mirror height ignoring the tilt would be wrong: the compensation matters") {
  const auto c = config();
  MirrorHeightEstimator est(c);
  const auto r = ranges(c, 1.5, 0, 15 * kDeg, 0, 1);
  const HeightEstimate wrong = est.process(ScanView{0, r, 0, 0}, 0, 0);  // told level
  CHECK(std::abs(wrong.raw_height - 1.5) > 0.01);
}

TEST_CASE("mirror height filters noise and follows a climb") {
  const auto c = config();
  MirrorHeightEstimator est(c);
  HeightEstimate h;
  double truth = 1.0;
  for (int k = 0; k < 60; ++k) {
    truth = 1.0 + 0.02 * k;  // 0.2 m/s climb
    h = est.process(ScanView{k * kScanPeriod, ranges(c, truth, 0, 0, 0.01, static_cast<unsigned>(k)), 0, 0}, 0, 0);
    REQUIRE(h.valid);
  }
  CHECK(h.height == Approx(truth).margin(0.01));
  CHECK(h.vertical_speed == Approx(0.2).margin(0.05));
  CHECK(h.sigma < 0.01);
}

TEST_CASE("mirror height keeps the sector that sees the floor when the other sees a frame") {
  const auto c = config();
  MirrorHeightEstimator est(c);
  for (int k = 0; k < 5; ++k) est.process(ScanView{k * kScanPeriod, ranges(c, 1.2, 0, 0, 0.005, 10u + static_cast<unsigned>(k)), 0, 0}, 0, 0);
  const double bump[2] = {0.4, 0.0};  // a 40 cm frame under sector 0
  const HeightEstimate h = est.process(ScanView{5 * kScanPeriod, ranges(c, 1.2, 0, 0, 0.005, 99, bump), 0, 0}, 0, 0);
  CHECK(h.valid);
  CHECK(h.sectors_disagree);
  CHECK(h.sectors_used == 1);
  CHECK(h.height == Approx(1.2).margin(0.01));
  CHECK(est.counters().disagreements == 1);
}

TEST_CASE("mirror height keeps one sector when a 3 cm plate's edge lies between them, not their average") {
  // Low: the sectors' means err by under 2 mm, so 3 cm apart they see two
  // floors; their average would bring half the plate's step in.
  const auto c = config();
  MirrorHeightEstimator est(c);
  for (int k = 0; k < 5; ++k) est.process(ScanView{k * kScanPeriod, ranges(c, 1.2, 0, 0, 0.01, 20u + static_cast<unsigned>(k)), 0, 0}, 0, 0);
  const double edge[2] = {0.03, 0.0};  // a 3 cm plate under sector 0 only
  const HeightEstimate h = est.process(ScanView{5 * kScanPeriod, ranges(c, 1.2, 0, 0, 0.01, 77, edge), 0, 0}, 0, 0);
  CHECK(h.sectors_disagree);
  CHECK(h.sectors_used == 1);
  CHECK(h.raw_height == Approx(1.2).margin(0.005));  // the floor, not 1.185
}

TEST_CASE("mirror height high up averages two sectors whose difference is within their own noise") {
  // At 4 m with 4 cm range noise a beam (the URG's 1 %), each sector's mean
  // errs by about 6 mm: 2.5 cm apart is noise, not two floors.
  const auto c = config();
  MirrorHeightEstimator est(c);
  for (int k = 0; k < 5; ++k) est.process(ScanView{k * kScanPeriod, ranges(c, 4.0, 0, 0, 0.04, 30u + static_cast<unsigned>(k)), 0, 0}, 0, 0);
  const double apart[2] = {0.025, 0.0};
  const HeightEstimate h = est.process(ScanView{5 * kScanPeriod, ranges(c, 4.0, 0, 0, 0.04, 78, apart), 0, 0}, 0, 0);
  CHECK_FALSE(h.sectors_disagree);
  CHECK(h.sectors_used == 2);
}

TEST_CASE("mirror height gates a short obstacle under both sectors, and accepts a step that persists") {
  auto c = config();
  MirrorHeightEstimator est(c);
  int k = 0;
  for (; k < 10; ++k) est.process(ScanView{k * kScanPeriod, ranges(c, 1.5, 0, 0, 0.005, static_cast<unsigned>(k)), 0, 0}, 0, 0);
  const double bump[2] = {0.5, 0.5};
  HeightEstimate h;
  for (int j = 0; j < c.accept_after - 1; ++j, ++k) {
    h = est.process(ScanView{k * kScanPeriod, ranges(c, 1.5, 0, 0, 0.005, 50u + static_cast<unsigned>(k), bump), 0, 0}, 0, 0);
    CHECK_FALSE(h.valid);
    CHECK(h.reason == HeightReason::gated);
    CHECK(h.height == Approx(1.5).margin(0.02));  // the obstacle did not pull the estimate
  }
  h = est.process(ScanView{k * kScanPeriod, ranges(c, 1.5, 0, 0, 0.005, 77, bump), 0, 0}, 0, 0);
  CHECK(h.valid);
  CHECK(h.reason == HeightReason::reset);
  CHECK(h.height == Approx(1.0).margin(0.01));  // the floor is 0.5 m higher now
  CHECK(est.counters().resets == 1);
}

TEST_CASE("mirror height says so when neither sector reads, and drops single spikes") {
  const auto c = config();
  MirrorHeightEstimator est(c);
  std::vector<float> none(769, 0.0f);
  const HeightEstimate h = est.process(ScanView{0, none, 0, 0}, 0, 0);
  CHECK_FALSE(h.valid);
  CHECK(h.reason == HeightReason::no_readings);
  auto r = ranges(c, 1.0, 0, 0, 0.002, 3);
  r[10] = 0.3f;  // one spurious short return in sector 0
  const HeightEstimate s = est.process(ScanView{kScanPeriod, r, 0, 0}, 0, 0);
  CHECK(s.valid);
  CHECK(s.height == Approx(1.0).margin(0.005));
  CHECK(est.counters().outlier_readings >= 1);
}
