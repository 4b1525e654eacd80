// The odometer through turns on the spot, over clean and poor floors (issue 17
// part 1): a turn gives the pair almost no baseline, so the floor's tilt is not
// observable from its two images; the tilt correction must hold its prior and
// the position must not step.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "estimation/vo/ground_plane_odometer.hpp"
#include "tests/estimation/vo/odometer_sequence.hpp"

using namespace estimation::vo;
using namespace estimation::vo::testing;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Score {
  double max_step_excess_turn = 0.0;  // m: a frame's position step beyond the truth's, in a turn
  double max_step_excess = 0.0;       // m: the same over every frame
  double nees_roll = 0.0, nees_pitch = 0.0;  // mean over frames after the first 20
  double max_pos_err = 0.0;
  double max_tilt_move_turn = 0.0;   // rad: the correction's largest move over a turn's frames
  int valid = 0, frames = 0;
};

Score score(const std::vector<SequenceFrame>& seq, const RunResult& r,
            const std::vector<Eigen::Vector2d>& err) {
  Score s;
  s.frames = static_cast<int>(seq.size());
  s.valid = r.valid;
  s.max_pos_err = r.max_pos_err;
  int n = 0;
  for (std::size_t k = 1; k < seq.size(); ++k) {
    const OdometerOutput& o = r.out[k];
    if (!o.valid) continue;
    const Eigen::Vector2d est(o.x - r.out[k - 1].x, o.y - r.out[k - 1].y);
    const Eigen::Vector2d tru(seq[k].truth.x - seq[k - 1].truth.x, seq[k].truth.y - seq[k - 1].truth.y);
    const double ex = (est - tru).norm();
    s.max_step_excess = std::max(s.max_step_excess, ex);
    if (turning(seq, k)) {
      s.max_step_excess_turn = std::max(s.max_step_excess_turn, ex);
      const Eigen::Vector2d d(o.quality.tilt_correction_roll - r.out[k - 1].quality.tilt_correction_roll,
                              o.quality.tilt_correction_pitch - r.out[k - 1].quality.tilt_correction_pitch);
      s.max_tilt_move_turn = std::max(s.max_tilt_move_turn, d.cwiseAbs().maxCoeff());
    }
    if (k >= 20 && o.quality.tilt_sigma_roll > 0.0) {
      const double er = o.quality.tilt_correction_roll + err[k].x();
      const double ep = o.quality.tilt_correction_pitch + err[k].y();
      s.nees_roll += er * er / (o.quality.tilt_sigma_roll * o.quality.tilt_sigma_roll);
      s.nees_pitch += ep * ep / (o.quality.tilt_sigma_pitch * o.quality.tilt_sigma_pitch);
      ++n;
    }
  }
  if (n > 0) {
    s.nees_roll /= n;
    s.nees_pitch /= n;
  }
  return s;
}

struct Case {
  const char* name;
  std::uint64_t floor_seed;
  double contrast, texel, flicker, noise;
};

Score fly(const Case& c, const std::vector<SequenceFrame>& seq, std::uint64_t err_seed,
          const OdometerConfig& cfg = OdometerConfig::defaults(), double walk = 0.015,
          Eigen::Vector2d bias = {2.0 * kDeg, -1.4 * kDeg}) {
  const CameraModel cam = small_camera();
  const Eigen::Isometry3d T_BS = downward_T_BS();
  FloorRenderer floor(cam, T_BS, procedural_texture(1024, c.floor_seed, c.contrast), c.texel);
  RunOptions opt;
  opt.feed_yaw = false;
  opt.feed_gyro = true;
  opt.attitude_error = attitude_error_walk(seq.size(), 20.0, bias, walk, err_seed);
  if (c.flicker > 0.0 || c.noise > 0.0) opt.tamper = poor_camera(c.flicker, c.noise, c.floor_seed);
  const RunResult r = run_sequence(cam, T_BS, floor, seq, cfg, opt);
  const Score s = score(seq, r, opt.attitude_error);
  if (std::getenv("VO_TURN_TRACE") && std::string(std::getenv("VO_TURN_TRACE")) == "frames") {
    for (std::size_t k = 1; k < seq.size(); ++k) {
      const OdometerOutput& o = r.out[k];
      const double ex = std::hypot(o.x - r.out[k - 1].x - (seq[k].truth.x - seq[k - 1].truth.x),
                                   o.y - r.out[k - 1].y - (seq[k].truth.y - seq[k - 1].truth.y));
      std::printf("%3zu %d t%d ex %6.2f mm  corr %7.3f %7.3f  true %7.3f %7.3f  sig %6.3f %6.3f res %.2f px\n", k,
                  o.valid, turning(seq, k) ? 1 : 0, 1e3 * ex, o.quality.tilt_correction_roll / kDeg,
                  o.quality.tilt_correction_pitch / kDeg, -opt.attitude_error[k].x() / kDeg,
                  -opt.attitude_error[k].y() / kDeg, o.quality.tilt_sigma_roll / kDeg,
                  o.quality.tilt_sigma_pitch / kDeg, o.quality.residual_px);
    }
  }
  const bool trace = std::getenv("VO_TURN_TRACE") != nullptr;  // =frames also prints each frame
  double snr = 0.0, res = 0.0;
  for (std::size_t k = 1; k < r.out.size(); ++k) {
    snr += r.out[k].quality.texture_snr / static_cast<double>(r.out.size() - 1);
    res += r.out[k].quality.residual_px / static_cast<double>(r.out.size() - 1);
  }
  if (trace) std::printf("snr %.1f res %.3f px\n", snr, res);
  if (trace)
    std::printf("%-28s valid %d/%d  step excess turn %.2f mm (all %.2f)  tilt move %.3f deg  NEES %.2f %.2f  max err %.1f mm\n",
              c.name, s.valid, s.frames, 1e3 * s.max_step_excess_turn, 1e3 * s.max_step_excess,
              s.max_tilt_move_turn / kDeg, s.nees_roll, s.nees_pitch, 1e3 * s.max_pos_err);
  return s;
}

const Case kClean{"clean floor", 21, 1.0, 0.004, 0.0, 0.0};
const Case kPoor[] = {
    {"poor floor A (1/3, 3 %, 3 gl)", 31, 1.0 / 3.0, 0.004, 0.03, 3.0},
    {"poor floor B (1/3, 4 %, 2 gl)", 32, 1.0 / 3.0, 0.006, 0.04, 2.0},
    {"poor floor C (1/4, 3 %, 3 gl)", 33, 0.25, 0.003, 0.03, 3.0},
};
const std::vector<SequenceFrame>& two_turns() {
  static const std::vector<SequenceFrame> s = turn_on_the_spot_flight(2);
  return s;
}
}  // namespace

// VO_TURN_TRACE=1 build/host/bin/test_vo_odometer "[.diagnostic]" prints the scores.
TEST_CASE("diagnostic: turns on the spot over clean and poor floors", "[.diagnostic]") {
  fly(kClean, two_turns(), 1);
  for (const Case& c : kPoor) fly(c, two_turns(), 2);
}

TEST_CASE("A turn on the spot moves the position by no more than 1 cm beyond the truth per frame, on a clean floor and three poor ones", "[turn]") {
  // Two 90-degree turns on the spot (0.02 rad and 2 mm a frame), onboard
  // mode, the fed roll/pitch 2 and -1.4 degrees off and walking by 0.015
  // rad/sqrt(s). Before the correction held the common error in such pairs
  // and measured the change with it held, a poor floor's frame stepped by
  // 8-12 mm and the track ended 9-11 cm off (clean: 2 mm, 4.9 cm).
  const Score clean = fly(kClean, two_turns(), 1);
  CHECK(clean.valid == clean.frames - 1);
  CHECK(clean.max_step_excess_turn < 0.002);
  CHECK(clean.max_pos_err < 0.01);
  for (const Case& c : kPoor) {
    INFO(c.name);
    const Score s = fly(c, two_turns(), 2);
    CHECK(s.valid == s.frames - 1);
    CHECK(s.max_step_excess_turn < 0.01);
    CHECK(s.max_step_excess < 0.01);
    CHECK(s.max_pos_err < 0.03);
  }
}

TEST_CASE("The tilt sigma is consistent (NEES 0.5-2 per axis) through turns on poor floors", "[turn]") {
  // Against the truth (the fed error's negative), frames 20 on, over the
  // three poor floors; each floor's mean is a few hundred correlated frames,
  // so each is held to 0.3-3 and the three together to 0.5-2. With the fit's
  // residual as the match noise and the change taken from the joint solve,
  // NEES was 35-90 here.
  double roll = 0.0, pitch = 0.0;
  for (const Case& c : kPoor) {
    INFO(c.name);
    const Score s = fly(c, two_turns(), 2);
    CHECK(s.nees_roll > 0.3);
    CHECK(s.nees_roll < 3.0);
    CHECK(s.nees_pitch > 0.3);
    CHECK(s.nees_pitch < 3.0);
    roll += s.nees_roll / 3.0;
    pitch += s.nees_pitch / 3.0;
  }
  CHECK(roll > 0.5);
  CHECK(roll < 2.0);
  CHECK(pitch > 0.5);
  CHECK(pitch < 2.0);
}
