// The roll/pitch correction of the onboard mode, on exact synthetic matches
// of a translating camera: it finds a bias, and it does not read the fed
// height's noise (a scale between the frames) as tilt.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "estimation/vo/floor_geometry.hpp"
#include "estimation/vo/tilt_estimator.hpp"
#include "tests/estimation/vo/synthetic_floor.hpp"

using namespace estimation::vo;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Flight {
  double roll_bias = 0.0, pitch_bias = 0.0;  // fed = true + bias
  double height_noise = 0.0;                 // relative, alternating sign per frame, in the fed height
  double max_scale_change = 0.03;
  int frames = 60;
};

// Runs the estimator over a straight flight at 0.6 m/s, 20 Hz, 1.6 m, with
// exact matches on a grid of floor points; returns the final correction.
Eigen::Vector2d run(const Flight& fl) {
  const Eigen::Isometry3d T_BS = testing::downward_T_BS();
  TiltEstimator::Settings st;
  st.max_scale_change = fl.max_scale_change;
  TiltEstimator est(st);
  const double h = 1.6, dt = 0.05;
  const Eigen::Vector2d t(0.6 * dt, 0.1 * dt);  // body motion per frame in L_prev
  const double dyaw = 0.01;
  std::vector<Eigen::Vector2d> xp, xc;
  for (int k = 1; k <= fl.frames; ++k) {
    // True attitude sways a little; the fed one is off by the bias.
    const double r0 = 0.03 * std::sin(0.3 * (k - 1)), p0 = 0.02 * std::cos(0.2 * (k - 1));
    const double r1 = 0.03 * std::sin(0.3 * k), p1 = 0.02 * std::cos(0.2 * k);
    const FloorProjector true_prev(T_BS, r0, p0, h), true_cur(T_BS, r1, p1, h);
    xp.clear();
    xc.clear();
    for (int i = -4; i <= 4; ++i) {
      for (int j = -3; j <= 3; ++j) {
        const Eigen::Vector2d p(0.15 * i, 0.15 * j);  // floor point in L_prev
        const Eigen::Vector2d d = p - t;
        const Eigen::Vector2d pc(std::cos(dyaw) * d.x() + std::sin(dyaw) * d.y(),
                                 -std::sin(dyaw) * d.x() + std::cos(dyaw) * d.y());
        Eigen::Vector2d a, b;
        if (true_prev.project(p, a) && true_cur.project(pc, b)) {
          xp.push_back(a);
          xc.push_back(b);
        }
      }
    }
    const double s0 = 1.0 + fl.height_noise * ((k - 1) % 2 ? 1.0 : -1.0);
    const double s1 = 1.0 + fl.height_noise * (k % 2 ? 1.0 : -1.0);
    const TiltFrame fp{r0 + fl.roll_bias, p0 + fl.pitch_bias, h * s0};
    const TiltFrame fc{r1 + fl.roll_bias, p1 + fl.pitch_bias, h * s1};
    est.observe(T_BS, fp, fc, xp, xc, dt);
  }
  return est.correction();
}

}  // namespace

TEST_CASE("The tilt estimator finds a roll and pitch bias of 2 and -1.4 degrees from a translating camera") {
  Flight fl;
  fl.roll_bias = 2.0 * kDeg;
  fl.pitch_bias = -1.4 * kDeg;
  const Eigen::Vector2d c = run(fl);
  // The correction is added to the fed attitude: it must undo the bias.
  CHECK(c.x() == Approx(-2.0 * kDeg).margin(0.1 * kDeg));
  CHECK(c.y() == Approx(1.4 * kDeg).margin(0.1 * kDeg));
}

TEST_CASE("The tilt estimator does not read 0.3 percent of height noise as tilt") {
  Flight fl;
  fl.height_noise = 0.003;
  const Eigen::Vector2d with_scale = run(fl);
  INFO("with the scale taken out: " << with_scale.x() / kDeg << ", " << with_scale.y() / kDeg << " deg");
  CHECK(with_scale.norm() < 0.1 * kDeg);
  // Without the scale in the model the same noise bends the estimate.
  fl.max_scale_change = 0.0;
  const Eigen::Vector2d without = run(fl);
  INFO("strictly rigid: " << without.x() / kDeg << ", " << without.y() / kDeg << " deg");
  CHECK(without.norm() > 3.0 * with_scale.norm());
}
