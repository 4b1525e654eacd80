#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include "estimation/vo/planar_motion.hpp"

using namespace estimation::vo;

namespace {
struct Matches {
  std::vector<Eigen::Vector2d> prev, cur;
};

// Floor points of the current frame, and where the previous frame saw them:
// prev = R(dyaw) cur + t.
Matches make_matches(const PlanarMotion& m, int n, double noise, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> pos(-0.6, 0.6);
  std::normal_distribution<double> err(0.0, noise > 0.0 ? noise : 1.0);
  Matches out;
  const Eigen::Rotation2Dd R(m.dyaw);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d c(pos(gen) + 0.3, pos(gen) * 0.7 - 0.1);
    Eigen::Vector2d p = R * c + Eigen::Vector2d(m.tx, m.ty);
    if (noise > 0.0) p += Eigen::Vector2d(err(gen), err(gen));
    out.cur.push_back(c);
    out.prev.push_back(p);
  }
  return out;
}
}  // namespace

TEST_CASE("Both solvers recover an exact motion and agree to 1e-9") {
  const PlanarMotion truth{0.031, -0.017, 0.045};
  const Matches mt = make_matches(truth, 40, 0.0, 1);
  PlanarMotion a, b;
  REQUIRE(solve_linear_lm(mt.prev, mt.cur, 5, 1e-12, a));
  REQUIRE(solve_rigid_closed_form(mt.prev, mt.cur, b));
  CHECK(std::abs(a.tx - truth.tx) < 1e-12);
  CHECK(std::abs(a.ty - truth.ty) < 1e-12);
  CHECK(std::abs(a.dyaw - truth.dyaw) < 1e-12);
  CHECK(std::abs(a.tx - b.tx) < 1e-9);
  CHECK(std::abs(a.ty - b.ty) < 1e-9);
  CHECK(std::abs(a.dyaw - b.dyaw) < 1e-9);
}

TEST_CASE("Solvers recover a large rotation exactly (beyond small-angle approximations)") {
  const PlanarMotion truth{-0.2, 0.35, 2.4};
  const Matches mt = make_matches(truth, 5, 0.0, 2);
  PlanarMotion a, b;
  REQUIRE(solve_linear_lm(mt.prev, mt.cur, 5, 1e-12, a));
  REQUIRE(solve_rigid_closed_form(mt.prev, mt.cur, b));
  CHECK(std::abs(b.dyaw - truth.dyaw) < 1e-12);
  CHECK(std::abs(a.dyaw - truth.dyaw) < 1e-10);
  CHECK(std::abs(a.tx - b.tx) < 1e-9);
}

TEST_CASE("The paper's linear least squares equals a generic least-squares solve of equation 8") {
  const Matches mt = make_matches({0.02, 0.01, -0.03}, 30, 0.004, 3);
  // Independent: build U and V of equation 9 and solve with a QR decomposition.
  Eigen::MatrixXd U(60, 4);
  Eigen::VectorXd V(60);
  for (int i = 0; i < 30; ++i) {
    const double a = mt.cur[static_cast<std::size_t>(i)].x(), b = mt.cur[static_cast<std::size_t>(i)].y();
    U.row(2 * i) << 1.0, 0.0, a, -b;
    U.row(2 * i + 1) << 0.0, 1.0, b, a;
    V(2 * i) = mt.prev[static_cast<std::size_t>(i)].x();
    V(2 * i + 1) = mt.prev[static_cast<std::size_t>(i)].y();
  }
  const Eigen::Vector4d ref = U.colPivHouseholderQr().solve(V);
  LinearMotion lin;
  REQUIRE(solve_linear_ls(mt.prev, mt.cur, lin));
  CHECK(lin.tx == Approx(ref(0)).epsilon(1e-10));
  CHECK(lin.ty == Approx(ref(1)).epsilon(1e-10));
  CHECK(lin.c == Approx(ref(2)).epsilon(1e-10));
  CHECK(lin.s == Approx(ref(3)).epsilon(1e-10));
  // With noise, c^2 + s^2 is not 1: that is why the paper refines.
  CHECK(std::abs(lin.c * lin.c + lin.s * lin.s - 1.0) > 1e-6);
}

TEST_CASE("On noisy matches LM reaches the closed-form optimum in a few iterations") {
  const PlanarMotion truth{0.05, -0.02, 0.08};
  const Matches mt = make_matches(truth, 60, 0.003, 4);
  LinearMotion lin;
  REQUIRE(solve_linear_ls(mt.prev, mt.cur, lin));
  PlanarMotion lm, cf;
  const int iters = refine_lm(mt.prev, mt.cur, {lin.tx, lin.ty, std::atan2(lin.s, lin.c)}, 20, 1e-14, lm);
  REQUIRE(iters >= 1);
  CHECK(iters <= 6);
  REQUIRE(solve_rigid_closed_form(mt.prev, mt.cur, cf));
  CHECK(std::abs(lm.tx - cf.tx) < 1e-9);
  CHECK(std::abs(lm.ty - cf.ty) < 1e-9);
  CHECK(std::abs(lm.dyaw - cf.dyaw) < 1e-9);
  // And both are close to the truth: 3 mm noise over 60 points, 0.7 m spread.
  CHECK(std::abs(cf.tx - truth.tx) < 0.003);
  CHECK(std::abs(cf.ty - truth.ty) < 0.003);
  CHECK(std::abs(cf.dyaw - truth.dyaw) < 0.01);
  // The optimum has a lower cost than the truth and than the unrefined linear solution.
  CHECK(rms_residual(cf, mt.prev, mt.cur) <= rms_residual(truth, mt.prev, mt.cur));
  CHECK(rms_residual(cf, mt.prev, mt.cur) < rms_residual({lin.tx, lin.ty, std::atan2(lin.s, lin.c)}, mt.prev, mt.cur));
}

TEST_CASE("Degenerate input (one point, or all points coinciding) is refused") {
  std::vector<Eigen::Vector2d> one{{0.1, 0.2}}, same{{0.1, 0.2}, {0.1, 0.2}, {0.1, 0.2}};
  PlanarMotion m;
  LinearMotion l;
  CHECK_FALSE(solve_rigid_closed_form(one, one, m));
  CHECK_FALSE(solve_linear_ls(one, one, l));
  CHECK_FALSE(solve_rigid_closed_form(same, same, m));
  CHECK_FALSE(solve_linear_ls(same, same, l));
}
