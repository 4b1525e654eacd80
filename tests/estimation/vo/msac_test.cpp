#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "estimation/vo/floor_geometry.hpp"
#include "estimation/vo/msac.hpp"
#include "tests/estimation/vo/synthetic_floor.hpp"

using namespace estimation::vo;

namespace {
struct Data {
  std::vector<Eigen::Vector2d> floor_prev, floor_cur, xn_prev, xn_cur;
  std::vector<std::uint8_t> is_inlier;
};

// Half the matches follow a known body motion (seen by a tilted camera pair),
// half are random.
Data make_data(int n, double noise_m, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> pos(-0.5, 0.5);
  std::normal_distribution<double> err(0.0, noise_m);
  const Eigen::Isometry3d T = testing::downward_T_BS();
  const FloorProjector prev(T, 0.04, -0.03, 1.1), cur(T, 0.01, 0.02, 1.05);
  const PlanarMotion m{0.04, -0.025, 0.06};
  const Eigen::Rotation2Dd R(m.dyaw);
  Data d;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d fc(pos(gen), pos(gen) * 0.7);
    Eigen::Vector2d fp = R * fc + Eigen::Vector2d(m.tx, m.ty);
    const bool inl = i % 2 == 0;
    if (inl) {
      fp += Eigen::Vector2d(err(gen), err(gen));
    } else {
      fp = Eigen::Vector2d(pos(gen), pos(gen) * 0.7);  // a wrong match
    }
    Eigen::Vector2d xp, xc;
    REQUIRE(prev.project(fp, xp));
    REQUIRE(cur.project(fc, xc));
    d.floor_prev.push_back(fp);
    d.floor_cur.push_back(fc);
    d.xn_prev.push_back(xp);
    d.xn_cur.push_back(xc);
    d.is_inlier.push_back(inl ? 1 : 0);
  }
  return d;
}

int count_agree(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b, std::uint8_t v) {
  int c = 0;
  for (std::size_t i = 0; i < a.size(); ++i) c += (a[i] == v && b[i] == v) ? 1 : 0;
  return c;
}
}  // namespace

TEST_CASE("2-point ground-motion MSAC with 50% outliers keeps the inliers and the motion") {
  const Data d = make_data(100, 0.001, 11);
  std::vector<std::uint8_t> mask(100);
  SeededRng rng(7);
  MsacSettings s;
  s.max_iterations = 100;
  s.threshold = 0.005;
  PlanarMotion m;
  const MsacResult r = msac_ground_motion(d.floor_prev, d.floor_cur, s, rng, mask, &m);
  REQUIRE(r.found);
  CHECK(count_agree(mask, d.is_inlier, 1) >= 48);   // nearly every true inlier
  CHECK(count_agree(mask, d.is_inlier, 0) >= 48);   // nearly every outlier rejected
  CHECK(std::abs(m.tx - 0.04) < 0.005);
  CHECK(std::abs(m.dyaw - 0.06) < 0.02);
}

TEST_CASE("Homography MSAC with 50% outliers separates floor matches from wrong ones") {
  const Data d = make_data(100, 0.0005, 12);
  std::vector<std::uint8_t> mask(100);
  SeededRng rng(9);
  MsacSettings s;
  s.max_iterations = 500;
  s.threshold = 2.0 / 230.0;  // 2 px at f = 230
  Eigen::Matrix3d H;
  const MsacResult r = msac_homography(d.xn_prev, d.xn_cur, s, rng, mask, &H);
  REQUIRE(r.found);
  CHECK(count_agree(mask, d.is_inlier, 1) >= 48);
  CHECK(count_agree(mask, d.is_inlier, 0) >= 45);
}

TEST_CASE("MSAC repeats exactly with the same seed") {
  const Data d = make_data(80, 0.002, 13);
  std::vector<std::uint8_t> m1(80), m2(80);
  MsacSettings s;
  s.threshold = 0.004;
  SeededRng r1(42), r2(42);
  PlanarMotion a, b;
  const MsacResult x = msac_ground_motion(d.floor_prev, d.floor_cur, s, r1, m1, &a);
  const MsacResult y = msac_ground_motion(d.floor_prev, d.floor_cur, s, r2, m2, &b);
  CHECK(x.iterations == y.iterations);
  CHECK(m1 == m2);
  CHECK(a.tx == b.tx);
  CHECK(a.dyaw == b.dyaw);
}

TEST_CASE("The 4-point homography maps its own samples exactly") {
  const Eigen::Vector2d cur[4] = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}};
  Eigen::Matrix3d Hk;
  Hk << 1.1, 0.05, 0.2, -0.03, 0.95, -0.1, 0.01, 0.02, 1.0;
  Eigen::Vector2d prev[4];
  for (int i = 0; i < 4; ++i) prev[i] = (Hk * cur[i].homogeneous()).hnormalized();
  Eigen::Matrix3d H;
  REQUIRE(homography_from_4(prev, cur, H));
  CHECK((H - Hk).norm() < 1e-10);
  // Three collinear points are refused.
  const Eigen::Vector2d line[4] = {{0.0, 0.0}, {1.0, 1.0}, {2.0, 2.0}, {0.0, 1.0}};
  CHECK_FALSE(homography_from_4(line, line, H));
}

TEST_CASE("SeededRng draws stay in range and cover it") {
  SeededRng r(1);
  int hist[7] = {};
  for (int i = 0; i < 7000; ++i) {
    const std::uint32_t v = r.below(7);
    REQUIRE(v < 7);
    ++hist[v];
  }
  for (int h : hist) CHECK(h > 800);
}

TEST_CASE("A height error on one frame (a scale about its nadir) is recovered and does not cost inliers") {
  std::mt19937 gen(21);
  std::uniform_real_distribution<double> pos(-1.5, 1.5);
  const PlanarMotion m{0.03, 0.01, 0.02};
  const Eigen::Rotation2Dd R(m.dyaw);
  const Eigen::Vector2d nadir(0.06, -0.03);
  const double true_scale = 1.006;  // the new frame's height was fed 0.6 % low
  std::vector<Eigen::Vector2d> prev, cur;
  for (int i = 0; i < 120; ++i) {
    const Eigen::Vector2d c(pos(gen), pos(gen) * 0.6);
    prev.push_back(R * (nadir + true_scale * (c - nadir)) + Eigen::Vector2d(m.tx, m.ty));
    cur.push_back(c);
  }
  CHECK(fit_scale_about(prev, cur, nadir, 0.03) == Approx(true_scale).epsilon(1e-12));
  CHECK(fit_scale_about(prev, cur, nadir, 0.003) == Approx(1.003));  // clamped
  // A tight threshold: the rigid model loses the far points, the scaled one keeps all.
  std::vector<std::uint8_t> mask(prev.size());
  MsacSettings s;
  s.threshold = 0.002;
  SeededRng r1(3), r2(3);
  const MsacResult rigid = msac_ground_motion(prev, cur, s, r1, mask);
  s.max_scale_change = 0.03;
  const MsacResult scaled = msac_ground_motion(prev, cur, s, r2, mask);
  CHECK(scaled.inliers == 120);
  CHECK(rigid.inliers < 100);
}
