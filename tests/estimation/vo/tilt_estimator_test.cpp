// The roll/pitch correction of the onboard mode, on exact synthetic matches
// of a translating camera: it finds a bias, and it does not read the fed
// height's noise (a scale between the frames) as tilt. In per-frame mode it
// also follows a fed error that changes from frame to frame, with or without
// translation.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "estimation/vo/floor_geometry.hpp"
#include "estimation/vo/tilt_estimator.hpp"
#include "tests/estimation/vo/synthetic_floor.hpp"

using namespace estimation::vo;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Flight {
  double roll_bias = 0.0, pitch_bias = 0.0;  // fed = true + bias
  // Fed error changing over time: roll and pitch off by these amplitudes
  // times sin(0.4 k) and cos(0.3 k) at frame k, on top of the bias.
  double roll_swing = 0.0, pitch_swing = 0.0;
  double height_noise = 0.0;                 // relative, alternating sign per frame, in the fed height
  double max_scale_change = 0.03;
  double speed = 0.6;                        // m/s forward (and a sixth of it sideways)
  double sway = 1.0;                         // of the true attitude: 0 holds it level
  bool per_frame = false;
  int frames = 60;
  double dyaw = 0.01;                        // rad per frame
  double match_noise = 0.0;                  // normalised image units, Gaussian, on the new frame's matches
};

struct Run {
  Eigen::Vector2d correction;  // the last frame's
  Eigen::Vector2d final_error;  // the last frame's fed + correction - true
  // A pair's error: the correction's change over the pair (the new frame's
  // minus the anchor's, as revised by the pair) plus the fed error's change.
  // Its sum over the pairs is what reaches the position (times the height).
  double max_pair_error = 0.0;
  double max_summed_pair_error = 0.0;
  int informative = 0;  // pairs that added information
  int held = 0;         // pairs that held the common error at its prior
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // the last frame's
};

// Runs the estimator over a straight flight at fl.speed, 20 Hz, 1.6 m, with
// exact matches on a grid of floor points.
Run run_flight(const Flight& fl) {
  const Eigen::Isometry3d T_BS = testing::downward_T_BS();
  TiltEstimator::Settings st;
  st.max_scale_change = fl.max_scale_change;
  st.per_frame = fl.per_frame;
  TiltEstimator est(st);
  Run out;
  auto fed_error = [&](int k) {
    return Eigen::Vector2d(fl.roll_bias + fl.roll_swing * std::sin(0.4 * k),
                           fl.pitch_bias + fl.pitch_swing * std::cos(0.3 * k));
  };
  Eigen::Vector2d summed = Eigen::Vector2d::Zero();
  const double h = 1.6, dt = 0.05;
  const Eigen::Vector2d t(fl.speed * dt, fl.speed / 6.0 * dt);  // body motion per frame in L_prev
  const double dyaw = fl.dyaw;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Eigen::Vector2d> xp, xc;
  for (int k = 1; k <= fl.frames; ++k) {
    // True attitude sways a little (which also moves the camera over the
    // floor); the fed one is off by the error.
    const double r0 = fl.sway * 0.03 * std::sin(0.3 * (k - 1)), p0 = fl.sway * 0.02 * std::cos(0.2 * (k - 1));
    const double r1 = fl.sway * 0.03 * std::sin(0.3 * k), p1 = fl.sway * 0.02 * std::cos(0.2 * k);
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
          xc.push_back(b + fl.match_noise * Eigen::Vector2d(noise(rng), noise(rng)));
        }
      }
    }
    const double s0 = 1.0 + fl.height_noise * ((k - 1) % 2 ? 1.0 : -1.0);
    const double s1 = 1.0 + fl.height_noise * (k % 2 ? 1.0 : -1.0);
    const Eigen::Vector2d e0 = fed_error(k - 1), e1 = fed_error(k);
    const TiltFrame fp{r0 + e0.x(), p0 + e0.y(), h * s0};
    const TiltFrame fc{r1 + e1.x(), p1 + e1.y(), h * s1};
    out.informative += est.observe(T_BS, fp, fc, xp, xc, dt) ? 1 : 0;
    out.held += est.held_common() ? 1 : 0;
    const Eigen::Vector2d pair = est.correction() - est.pair_anchor_correction() + (e1 - e0);
    summed += pair;
    out.max_pair_error = std::max(out.max_pair_error, pair.cwiseAbs().maxCoeff());
    out.max_summed_pair_error = std::max(out.max_summed_pair_error, summed.cwiseAbs().maxCoeff());
    out.final_error = e1 + est.correction();
  }
  out.correction = est.correction();
  out.covariance = est.covariance();
  return out;
}

Eigen::Vector2d run(const Flight& fl) { return run_flight(fl).correction; }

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

TEST_CASE("Per-frame tilt correction finds a roll and pitch bias of 2 and -1.4 degrees as the shared one does") {
  Flight fl;
  fl.roll_bias = 2.0 * kDeg;
  fl.pitch_bias = -1.4 * kDeg;
  fl.per_frame = true;
  const Eigen::Vector2d c = run(fl);
  CHECK(c.x() == Approx(-2.0 * kDeg).margin(0.1 * kDeg));
  CHECK(c.y() == Approx(1.4 * kDeg).margin(0.1 * kDeg));
}

TEST_CASE("Per-frame tilt correction follows a fed error that swings by 1 degree from frame to frame") {
  // The fed error changes by up to 0.4 and 0.3 degrees between frames (the
  // real log's changes are 0.14 degrees rms per 50 ms).
  Flight fl;
  fl.roll_bias = 2.0 * kDeg;
  fl.pitch_bias = -1.4 * kDeg;
  fl.roll_swing = 1.0 * kDeg;
  fl.pitch_swing = 1.0 * kDeg;
  fl.per_frame = true;
  const Run per_frame = run_flight(fl);
  INFO("per frame: pair " << per_frame.max_pair_error / kDeg << " deg, summed "
                          << per_frame.max_summed_pair_error / kDeg << " deg, final "
                          << per_frame.final_error.x() / kDeg << ", " << per_frame.final_error.y() / kDeg);
  CHECK(per_frame.max_pair_error < 0.001 * kDeg);
  CHECK(per_frame.max_summed_pair_error < 0.01 * kDeg);
  CHECK(per_frame.final_error.cwiseAbs().maxCoeff() < 0.1 * kDeg);
  // Shared: the change stays in (the correction is common to both frames).
  fl.per_frame = false;
  const Run shared = run_flight(fl);
  INFO("shared: pair " << shared.max_pair_error / kDeg << " deg, summed " << shared.max_summed_pair_error / kDeg);
  CHECK(shared.max_pair_error > 0.2 * kDeg);
  CHECK(shared.max_summed_pair_error > 1.0 * kDeg);
}

TEST_CASE("Per-frame tilt correction measures the change without translation, which the shared one cannot") {
  Flight fl;
  fl.roll_swing = 1.0 * kDeg;
  fl.pitch_swing = 1.0 * kDeg;
  fl.speed = 0.0;  // hovering, level: the camera does not move over the floor
  fl.sway = 0.0;
  fl.per_frame = true;
  const Run per_frame = run_flight(fl);
  INFO("per frame: pair " << per_frame.max_pair_error / kDeg << " deg, summed "
                          << per_frame.max_summed_pair_error / kDeg << " deg");
  CHECK(per_frame.informative == fl.frames);
  CHECK(per_frame.max_summed_pair_error < 0.01 * kDeg);
  fl.per_frame = false;
  const Run shared = run_flight(fl);
  CHECK(shared.max_summed_pair_error > 1.0 * kDeg);
}

TEST_CASE("Per-frame tilt correction does not read 0.3 percent of height noise as tilt") {
  Flight fl;
  fl.height_noise = 0.003;
  fl.per_frame = true;
  const Run r = run_flight(fl);
  INFO("correction " << r.correction.x() / kDeg << ", " << r.correction.y() / kDeg << " deg, summed pair error "
                     << r.max_summed_pair_error / kDeg);
  CHECK(r.correction.norm() < 0.1 * kDeg);
  CHECK(r.max_summed_pair_error < 0.05 * kDeg);
}

TEST_CASE("The tilt correction holds its prior when the pair has no baseline") {
  // Turning on the spot (and hovering) over exact matches with the fed
  // attitude 2 and -1.4 degrees off. The floor's normal is not observable
  // from the pair: every pair holds the anchor's correction, the common error
  // stays at its prior (zero) and its variance is the prior's grown by the
  // walk, not shrunk by information the pair does not have.
  Flight fl;
  fl.per_frame = true;
  fl.speed = 0.0;
  fl.sway = 0.0;
  fl.roll_bias = 2.0 * kDeg;
  fl.pitch_bias = -1.4 * kDeg;
  fl.frames = 40;
  for (double dyaw : {0.02, 0.0}) {
    fl.dyaw = dyaw;
    INFO("yaw per frame " << dyaw);
    const Run r = run_flight(fl);
    INFO("correction " << r.correction.x() / kDeg << ", " << r.correction.y() / kDeg << " deg");
    CHECK(r.held == fl.frames);
    CHECK(r.correction.cwiseAbs().maxCoeff() < 0.02 * kDeg);
    CHECK(std::sqrt(r.covariance(0, 0)) > 0.049);  // the prior's sigma (0.05 rad), not shrunk
    CHECK(std::sqrt(r.covariance(1, 1)) > 0.049);
    CHECK(std::abs(r.final_error.x()) < 3.0 * std::sqrt(r.covariance(0, 0)));
  }
  // The same flight translating at 0.6 m/s does observe it.
  fl.speed = 0.6;
  const Run moving = run_flight(fl);
  CHECK(moving.held == 0);
  CHECK(moving.final_error.cwiseAbs().maxCoeff() < 0.3 * kDeg);
}

TEST_CASE("In a turn on the spot the change between frames is measured as well as when translating") {
  // 0.2 px of match noise (a 190 px focal length), the fed error 2 degrees
  // off: the change is measured with the common error held. Solved jointly
  // with the common error and given the precision it has with the common
  // error known, it erred by up to 0.69 degrees a pair in the turn against
  // 0.26 when translating.
  Flight fl;
  fl.per_frame = true;
  fl.match_noise = 0.2 / 190.0;
  fl.roll_bias = 2.0 * kDeg;
  fl.speed = 0.25;
  fl.dyaw = 0.0;
  const Run straight = run_flight(fl);
  fl.speed = 0.0;
  fl.dyaw = 0.02;
  const Run turn = run_flight(fl);
  INFO("pair error: straight " << straight.max_pair_error / kDeg << ", turn " << turn.max_pair_error / kDeg << " deg");
  CHECK(turn.held > 0);
  CHECK(turn.max_pair_error < 1.3 * straight.max_pair_error);
  CHECK(turn.max_pair_error < 0.35 * kDeg);
}
