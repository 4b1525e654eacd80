#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "estimation/evaluation/metrics.hpp"

using namespace estimation::evaluation;
constexpr double kDeg = std::numbers::pi / 180.0;

namespace {
StampedPose xyyaw(TimeNs t, double x, double y, double yaw_deg) { return pose_from_xyz_rpy(t, x, y, 1.0, 0, 0, yaw_deg * kDeg); }
}  // namespace

TEST_CASE("association pairs nearest timestamps within the tolerance, each truth pose once") {
  Trajectory a = {xyyaw(100, 0, 0, 0), xyyaw(200, 0, 0, 0), xyyaw(300, 0, 0, 0), xyyaw(1000, 0, 0, 0)};
  Trajectory b = {xyyaw(95, 0, 0, 0), xyyaw(190, 0, 0, 0), xyyaw(310, 0, 0, 0), xyyaw(600, 0, 0, 0)};
  const auto m = associate(a, b, 15);
  REQUIRE(m.size() == 3);
  CHECK(m[0] == std::pair<std::size_t, std::size_t>{0, 0});
  CHECK(m[1] == std::pair<std::size_t, std::size_t>{1, 1});
  CHECK(m[2] == std::pair<std::size_t, std::size_t>{2, 2});
  CHECK(associate(a, b, 4).empty());
}

TEST_CASE("the paper's errors are mean absolute x, y in cm and yaw in degrees, wrapped") {
  // Worked by hand: |dx| = 1, 3 cm -> 2 cm; |dy| = 2, 0 cm -> 1 cm;
  // yaw 10 vs 9 deg -> 1; 179 vs -179 deg -> 2 (across the wrap, not 358): mean 1.5 deg.
  Trajectory g = {xyyaw(0, 1.00, 2.00, 9), xyyaw(1, 2.00, 3.00, -179)};
  Trajectory e = {xyyaw(0, 1.01, 1.98, 10), xyyaw(1, 1.97, 3.00, 179)};
  const auto p = paper_errors(e, g);
  CHECK(p.n == 2);
  CHECK(p.x_cm == Approx(2.0));
  CHECK(p.y_cm == Approx(1.0));
  CHECK(p.yaw_deg == Approx(1.5));
}

TEST_CASE("ATE without alignment sees an offset that SE(2) alignment removes") {
  // Truth along x; the estimate is the truth shifted by 10 cm in y.
  Trajectory g, e, r;
  for (int i = 0; i < 5; ++i) {
    g.push_back(xyyaw(i, i, 0.0, 0));
    e.push_back(xyyaw(i, i, 0.1, 0));
  }
  CHECK(ate_rmse(e, g, Alignment::none) == Approx(0.1));
  CHECK(ate_rmse(e, g, Alignment::se2) == Approx(0.0).margin(1e-12));
  // A rotated copy (30 deg about a point) aligns to zero under SE(2) and SE(3).
  const Eigen::AngleAxisd rot(30 * kDeg, Eigen::Vector3d::UnitZ());
  for (const auto& s : g) {
    StampedPose x = s;
    x.p = rot * (s.p - Eigen::Vector3d(2, 1, 0)) + Eigen::Vector3d(0.5, -0.3, 0);
    r.push_back(x);
  }
  CHECK(ate_rmse(r, g, Alignment::none) > 0.3);
  CHECK(ate_rmse(r, g, Alignment::se2) == Approx(0.0).margin(1e-9));
  CHECK(ate_rmse(r, g, Alignment::se3) == Approx(0.0).margin(1e-9));
}

TEST_CASE("ATE with SE(2) alignment leaves the error alignment cannot explain") {
  // Two points: truth (0,0), (2,0); estimate (0,0), (2,0.2): the best rigid fit leaves
  // each point 0.1 off perpendicular... by hand: centred e = (-1,-0.1), (1,0.1); rotated
  // onto (-1,0),(1,0) exactly (same length? |e| = sqrt(1.01) vs 1), residual = sqrt(1.01) - 1.
  Trajectory g = {xyyaw(0, 0, 0, 0), xyyaw(1, 2, 0, 0)};
  Trajectory e = {xyyaw(0, 0, 0, 0), xyyaw(1, 2, 0.2, 0)};
  CHECK(ate_rmse(e, g, Alignment::se2) == Approx(std::sqrt(1.01) - 1.0));
  CHECK(ate_rmse(e, g, Alignment::none) == Approx(std::sqrt(0.04 / 2)));
}

TEST_CASE("drift is the horizontal end-point error over the truth's horizontal path length") {
  // A 1 m square walked once (4 m); the estimate ends 20 cm off: 5 %.
  Trajectory g = {xyyaw(0, 0, 0, 0), xyyaw(1, 1, 0, 0), xyyaw(2, 1, 1, 0), xyyaw(3, 0, 1, 0), xyyaw(4, 0, 0, 0)};
  Trajectory e = g;
  e.back().p = {0.12, 0.16, 5.0};  // z is not part of it
  CHECK(path_length_xy(g) == Approx(4.0));
  CHECK(drift_percent(e, g) == Approx(5.0));
}

TEST_CASE("percentiles interpolate between order statistics") {
  const std::vector<double> v = {5, 1, 4, 2, 3};
  const auto p = percentiles(v);
  CHECK(p.n == 5);
  CHECK(p.mean == Approx(3.0));
  CHECK(p.p50 == Approx(3.0));
  CHECK(p.p90 == Approx(4.6));   // 0.9 * 4 = 3.6 -> 4 + 0.6 * (5 - 4)
  CHECK(p.p99 == Approx(4.96));
  CHECK(p.max == 5.0);
  CHECK(percentile({}, 0.5) == 0.0);
  CHECK(percentile({7.0}, 0.99) == 7.0);
}
