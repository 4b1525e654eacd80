// The whole odometer on short rendered flights with known motion.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <opencv2/core.hpp>

#include "estimation/vo/ground_plane_odometer.hpp"
#include "tests/estimation/vo/odometer_sequence.hpp"

using namespace estimation::vo;
using namespace estimation::vo::testing;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct World {
  CameraModel cam = small_camera();
  Eigen::Isometry3d T_BS = downward_T_BS();
  FloorRenderer renderer{cam, T_BS, procedural_texture(1024, 21), 0.004};
};
World& world() {
  static World w;
  return w;
}
const std::vector<SequenceFrame>& flight40() {
  static const std::vector<SequenceFrame> s = smooth_flight(40);
  return s;
}
RunResult run(const OdometerConfig& cfg, const RunOptions& opt,
              const std::vector<SequenceFrame>& seq = flight40()) {
  World& w = world();
  return run_sequence(w.cam, w.T_BS, w.renderer, seq, cfg, opt);
}
}  // namespace

TEST_CASE("Ground-truth attitude: every outlier model and solver follows a rendered flight within 3 mm") {
  RunOptions opt;
  opt.feed_yaw = true;
  for (int c = 0; c < 5; ++c) {
    OdometerConfig cfg = c == 4 ? OdometerConfig::paper_plain() : OdometerConfig::defaults();
    if (c < 4) {
      cfg.outlier_model = (c & 1) ? OutlierModel::homography : OutlierModel::ground_motion_2pt;
      cfg.solver = (c & 2) ? MotionSolver::linear_lm : MotionSolver::closed_form_rigid;
    }
    INFO("configuration " << c);
    const RunResult r = run(cfg, opt);
    CHECK(r.path_length > 0.45);
    CHECK(r.valid == 39);  // all but the first frame
    CHECK(r.out.front().reason == NoMeasurementReason::first_frame);
    CHECK(r.max_pos_err < 0.003);
    CHECK(r.final_yaw_err < 1e-9);  // the fed yaw is the output yaw
  }
}

TEST_CASE("Yaw not fed: the heading from the odometer alone stays within 0.1 degree") {
  RunOptions opt;
  opt.feed_yaw = false;
  for (const OdometerConfig& cfg : {OdometerConfig::defaults(), OdometerConfig::paper_plain()}) {
    const RunResult r = run(cfg, opt);
    CHECK(r.valid == 39);
    CHECK(r.final_yaw_err < 0.1 * kDeg);
    CHECK(r.max_pos_err < 0.003);
    // The true heading changed by far more than the error.
    CHECK(std::abs(flight40().back().truth.yaw - flight40().front().truth.yaw) > 10.0 * kDeg);
  }
}

TEST_CASE("Quality figures of a healthy run: nearly all tracks are inliers, residual well under a pixel") {
  const RunResult r = run(OdometerConfig::defaults(), RunOptions{});
  for (std::size_t k = 1; k < r.out.size(); ++k) {
    const OdometerOutput& o = r.out[k];
    REQUIRE(o.valid);
    CHECK(o.quality.tracked >= 60);
    CHECK(o.quality.inlier_ratio > 0.9);
    CHECK(o.quality.residual_px < 0.5);
    CHECK(o.quality.cell_coverage >= 0.75);
    CHECK(o.increment_covariance(0, 0) > 0.0);
    CHECK(o.covariance(0, 0) >= r.out[k - 1].covariance(0, 0));  // dead reckoning: grows
  }
  // The filtered velocity is the flight's (finite difference of the truth).
  const OdometerOutput& last = r.out.back();
  const auto& s = flight40();
  const double vx = (s[39].truth.x - s[38].truth.x) / 0.05, vy = (s[39].truth.y - s[38].truth.y) / 0.05;
  CHECK(last.vx == Approx(vx).margin(0.01));
  CHECK(last.vy == Approx(vy).margin(0.01));
}

TEST_CASE("Roll and pitch biased by 2 and 1.4 degrees: the tilt estimate recovers the bias and the heading") {
  static const std::vector<SequenceFrame> seq = smooth_flight(100);
  RunOptions opt;
  opt.feed_yaw = false;
  opt.roll_bias = 2.0 * kDeg;
  opt.pitch_bias = -1.4 * kDeg;
  OdometerConfig plain = OdometerConfig::defaults();
  plain.aid.estimate_tilt_correction = false;
  const RunResult without = run(plain, opt, seq);
  const RunResult with = run(OdometerConfig::defaults(), opt, seq);
  // The bias really matters: it bends the heading.
  CHECK(without.final_yaw_err > 1.0 * kDeg);
  CHECK(with.final_yaw_err < 0.3 * kDeg);
  CHECK(with.final_pos_err < 0.3 * without.final_pos_err);
  const Quality& q = with.out.back().quality;
  CHECK(q.tilt_correction_roll == Approx(-opt.roll_bias).margin(0.1 * kDeg * 3));
  CHECK(q.tilt_correction_pitch == Approx(-opt.pitch_bias).margin(0.1 * kDeg * 3));
}

TEST_CASE("Gyro aid with a gyro reading 6.6 percent low: the heading holds and the scale moves to the truth") {
  static const std::vector<SequenceFrame> seq = smooth_flight(100);
  RunOptions opt;
  opt.feed_yaw = false;
  opt.roll_bias = 2.0 * kDeg;
  opt.feed_gyro = true;
  opt.gyro_scale = 0.934;
  const RunResult r = run(OdometerConfig::defaults(), opt, seq);
  CHECK(r.valid == 99);
  CHECK(r.final_yaw_err < 0.3 * kDeg);
  CHECK(r.out.back().quality.gyro_scale > 1.02);  // from 1.0 towards 1/0.934 = 1.071
  CHECK(r.out.back().quality.gyro_scale < 1.09);
}

TEST_CASE("A black frame gives no measurement (too dark), holds the pose, and tracking resumes after it") {
  RunOptions opt;
  opt.tamper = [](int k, cv::Mat& img) {
    if (k == 10) img.setTo(cv::Scalar(0));
  };
  const RunResult r = run(OdometerConfig::defaults(), opt);
  CHECK_FALSE(r.out[10].valid);
  CHECK(r.out[10].reason == NoMeasurementReason::image_too_dark);
  CHECK(r.out[10].x == r.out[9].x);
  CHECK(r.out[10].y == r.out[9].y);
  CHECK(r.out[11].valid);  // tracked against frame 9, across the black one
  CHECK(r.valid == 38);
  CHECK(r.final_pos_err < 0.003);  // nothing of the motion was lost
}

TEST_CASE("A textureless frame gives no measurement with reason textureless") {
  RunOptions opt;
  opt.tamper = [](int k, cv::Mat& img) {
    if (k == 12) img.setTo(cv::Scalar(140));
  };
  const RunResult r = run(OdometerConfig::defaults(), opt);
  CHECK_FALSE(r.out[12].valid);
  CHECK(r.out[12].reason == NoMeasurementReason::textureless);
  CHECK(r.out[12].x == r.out[11].x);
  CHECK(r.out[13].valid);
  CHECK(r.final_pos_err < 0.003);
}

TEST_CASE("A jump (frame from elsewhere on the floor) gives no measurement and no wild pose") {
  World& w = world();
  RunOptions opt;
  cv::Mat elsewhere;
  BodyPose far = flight40()[15].truth;
  far.x += 1.3;
  far.y -= 0.9;
  far.yaw += 1.0;
  w.renderer.render(far, elsewhere);
  opt.tamper = [&](int k, cv::Mat& img) {
    if (k == 15) elsewhere.copyTo(img);
  };
  const RunResult r = run(OdometerConfig::defaults(), opt);
  CHECK_FALSE(r.out[15].valid);
  CHECK(r.out[15].reason != NoMeasurementReason::none);
  // No jump in the output: at most the coasting of one frame at 0.25 m/s.
  CHECK(std::hypot(r.out[15].x - r.out[14].x, r.out[15].y - r.out[14].y) < 0.03);
  CHECK(r.out[17].valid);  // recovered two frames later
  CHECK(r.max_pos_err < 0.02);
}

TEST_CASE("A moving object over part of the floor is rejected as outliers") {
  World& w = world();
  const cv::Mat other = procedural_texture(256, 99);
  RunOptions opt;
  opt.feed_yaw = false;
  opt.tamper = [&](int k, cv::Mat& img) {
    // A 120x100 patch of other texture that slides 6 px per frame against the floor.
    const cv::Rect dst(100, 60, 120, 100);
    other(cv::Rect((6 * k) % 120, 20, 120, 100)).copyTo(img(dst));
  };
  (void)w;
  const RunResult r = run(OdometerConfig::defaults(), opt);
  CHECK(r.valid >= 37);
  // 6 mm: the per-frame tilt correction's own noise reaches the position when
  // the fed attitude is already right (3.3 mm with the shared correction,
  // 4.6 mm with the per-frame one; docs/vo.md).
  CHECK(r.max_pos_err < 0.006);
  CHECK(r.final_yaw_err < 0.15 * kDeg);
  int frames_with_outliers = 0;
  for (const auto& o : r.out) frames_with_outliers += (o.valid && o.quality.inliers < o.quality.tracked) ? 1 : 0;
  CHECK(frames_with_outliers > 5);
}

TEST_CASE("A low-contrast floor (intensity spread of 4 grey levels) is still tracked") {
  World& w = world();
  FloorRenderer dull(w.cam, w.T_BS, procedural_texture(1024, 22, 0.1), 0.004);
  RunOptions opt;
  opt.feed_yaw = false;
  const RunResult r = run_sequence(w.cam, w.T_BS, dull, flight40(), OdometerConfig::defaults(), opt);
  CHECK(r.valid >= 36);
  CHECK(r.max_pos_err < 0.004);
}

TEST_CASE("A camera tilted 30 degrees forward and offset (general extrinsic) is handled") {
  World& w = world();
  Eigen::Isometry3d T = downward_T_BS({0.1, -0.03, -0.05});
  T.linear() = Eigen::AngleAxisd(-0.5236, Eigen::Vector3d::UnitY()).toRotationMatrix() * T.linear();
  FloorRenderer tilted(w.cam, T, procedural_texture(1024, 21), 0.004);
  RunOptions opt;
  opt.feed_yaw = false;
  const RunResult r = run_sequence(w.cam, T, tilted, flight40(), OdometerConfig::defaults(), opt);
  CHECK(r.valid == 39);
  CHECK(r.max_pos_err < 0.003);
  CHECK(r.final_yaw_err < 0.1 * kDeg);
}

TEST_CASE("Bad input gives no measurement with reason bad_input and leaves the state alone") {
  World& w = world();
  GroundPlaneOdometer odo(w.cam, w.T_BS);
  cv::Mat img;
  w.renderer.render(flight40()[0].truth, img);
  FrameInput in;
  in.t = 1000;
  in.image = img;
  in.height = 1.0;
  CHECK(odo.process(in).reason == NoMeasurementReason::first_frame);
  FrameInput wrong_size = in;
  wrong_size.t = 2000;
  wrong_size.image = img(cv::Rect(0, 0, 100, 100));
  CHECK(odo.process(wrong_size).reason == NoMeasurementReason::bad_input);
  FrameInput same_time = in;  // time must increase
  CHECK(odo.process(same_time).reason == NoMeasurementReason::bad_input);
  FrameInput nan_roll = in;
  nan_roll.t = 3000;
  nan_roll.roll = std::numeric_limits<double>::quiet_NaN();
  CHECK(odo.process(nan_roll).reason == NoMeasurementReason::bad_input);
  FrameInput below_floor = in;
  below_floor.t = 4000;
  below_floor.height = -0.5;
  CHECK(odo.process(below_floor).reason == NoMeasurementReason::bad_input);
  FrameInput colour = in;
  colour.t = 5000;
  colour.image = cv::Mat(img.size(), CV_8UC3, cv::Scalar(1, 2, 3));
  const OdometerOutput o = odo.process(colour);
  CHECK(o.reason == NoMeasurementReason::bad_input);
  CHECK(o.x == 0.0);
  CHECK(o.y == 0.0);
}

TEST_CASE("A long gap between frames restarts tracking instead of measuring across it") {
  World& w = world();
  GroundPlaneOdometer odo(w.cam, w.T_BS);
  cv::Mat a, b;
  w.renderer.render(flight40()[0].truth, a);
  w.renderer.render(flight40()[1].truth, b);
  FrameInput in;
  in.t = 1'000'000'000;
  in.image = a;
  in.height = flight40()[0].truth.height;
  odo.process(in);
  in.t += 2'000'000'000;  // 2 s later
  in.image = b;
  const OdometerOutput o = odo.process(in);
  CHECK_FALSE(o.valid);
  CHECK(o.reason == NoMeasurementReason::frame_gap);
}

TEST_CASE("Two runs of the same input give bit-identical outputs") {
  RunOptions opt;
  opt.feed_yaw = false;
  const RunResult a = run(OdometerConfig::defaults(), opt);
  const RunResult b = run(OdometerConfig::defaults(), opt);
  REQUIRE(a.out.size() == b.out.size());
  for (std::size_t k = 0; k < a.out.size(); ++k) {
    CHECK(a.out[k].x == b.out[k].x);
    CHECK(a.out[k].y == b.out[k].y);
    CHECK(a.out[k].yaw == b.out[k].yaw);
    CHECK(a.out[k].quality.inliers == b.out[k].quality.inliers);
  }
}

TEST_CASE("reset() restarts from the given pose") {
  World& w = world();
  GroundPlaneOdometer odo(w.cam, w.T_BS);
  odo.reset({1.5, -2.0, 0.5});
  cv::Mat img;
  w.renderer.render(flight40()[0].truth, img);
  FrameInput in;
  in.t = 10;
  in.image = img;
  in.height = 1.0;
  const OdometerOutput o = odo.process(in);
  CHECK(o.x == 1.5);
  CHECK(o.y == -2.0);
  CHECK(o.yaw == 0.5);
  CHECK(o.z == 1.0);
}

TEST_CASE("752x480 camera with a strong barrel distortion: the default (halved image) tracks within 3 mm") {
  const CameraModel cam = full_camera();
  const Eigen::Isometry3d T = downward_T_BS();
  FloorRenderer big(cam, T, procedural_texture(1024, 23), 0.002);
  static const std::vector<SequenceFrame> seq = smooth_flight(30, 20.0, 0.5);
  RunOptions opt;
  opt.feed_yaw = false;
  const RunResult r = run_sequence(cam, T, big, seq, OdometerConfig::defaults(), opt);
  CHECK(r.valid == 29);
  CHECK(r.path_length > 0.6);
  CHECK(r.max_pos_err < 0.003);
  CHECK(r.final_yaw_err < 0.1 * kDeg);
  for (std::size_t k = 2; k < r.out.size(); ++k) CHECK(r.out[k].quality.inliers >= 50);
}

TEST_CASE("Exposure jumping by up to 30 percent between frames: brightness compensation keeps the track") {
  RunOptions opt;
  opt.feed_yaw = false;
  opt.tamper = [](int k, cv::Mat& img) { img.convertTo(img, CV_8U, 1.0 + 0.3 * std::sin(1.7 * k), 0.0); };
  const RunResult with = run(OdometerConfig::defaults(), opt);
  OdometerConfig off = OdometerConfig::defaults();
  off.tracker.compensate_exposure = false;
  const RunResult without = run(off, opt);
  CHECK(with.valid == 39);
  // 4 mm: as above, the per-frame tilt correction's noise (1.5 mm shared, 3.4 mm per frame).
  CHECK(with.max_pos_err < 0.004);
  CHECK(with.final_yaw_err < 0.1 * kDeg);
  // The same flight without compensation loses frames or accuracy.
  CHECK((without.valid < 35 || without.max_pos_err > 0.01));
}
