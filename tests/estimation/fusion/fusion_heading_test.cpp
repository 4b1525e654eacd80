// The heading without an absolute reference (issue 17 part 2): with only
// relative sources the fused yaw must hold the odometer's own, however the
// IMU's prediction disagrees with the odometer's translation; with the
// tracker the heading is observable and is corrected through the
// translation as before.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "estimation/fusion/fusion_core.hpp"
#include "estimation/fusion/fusion_filter.hpp"
#include "hal/kit/angles.hpp"
#include "tests/estimation/fusion/fusion_scenario.hpp"

using namespace fusion_test;
using estimation::fusion::FusionCore;
using estimation::fusion::FusionFilter;
using estimation::fusion::ImuInput;
using estimation::fusion::OdometryInput;
using estimation::fusion::Source;
using hal::kit::angle_difference;

namespace {

// The IMU of the ellipse flight with a biased gyro (0.01 rad/s about z,
// 34 degrees of heading a minute) and an accelerometer whose
// horizontal offset wanders as the autopilot's tilt error does on the real
// log (1.5 degrees of tilt, g * 1.5 deg = 0.26 m/s^2, swinging over 7 and 11 s).
ImuInput biased_imu(TimeNs t, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Truth s = truth(t);
  ImuInput imu;
  imu.t = t;
  imu.gyro = body_rate(t) + Eigen::Vector3d(0.0, 0.0, 0.01) + 0.003 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  const double x = sec(t);
  const Eigen::Vector3d tilt_error(0.26 * std::sin(2 * kPi * x / 7.0), 0.26 * std::cos(2 * kPi * x / 11.0), 0.0);
  imu.accel = s.R.transpose() * (s.a + Eigen::Vector3d(0, 0, 9.81)) + tilt_error;
  return imu;
}

// The true motion since `from`, in the level body frame at `from`, as a
// camera odometer reports it (exactly; claiming 3 mm and 0.2 mrad).
OdometryInput true_increment(TimeNs from, TimeNs to) {
  const Truth a = truth(from), b = truth(to);
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const Eigen::Vector3d d = b.p - a.p;
  OdometryInput in;
  in.t = to;
  in.t_prev = from;
  in.valid = true;
  in.dx = c * d.x() + s * d.y();
  in.dy = -s * d.x() + c * d.y();
  in.dyaw = angle_difference(b.yaw, a.yaw);
  in.covariance = Eigen::Vector3d(0.003 * 0.003, 0.003 * 0.003, 0.0002 * 0.0002).asDiagonal();
  return in;
}

// Flies the filter alone on the IMU and the camera's increments for 40 s;
// returns the largest yaw error [rad] at the camera's frames.
double worst_yaw_error(bool heading_reference) {
  FusionFilter f;
  const Truth s0 = truth(0);
  estimation::fusion::FilterInitial init;
  f.initialise(0, s0.p, s0.yaw, init, s0.v);
  f.set_heading_reference(heading_reference);
  std::mt19937 rng(3);
  double worst = 0.0;
  TimeNs prev_frame = 0;
  for (TimeNs t = 10 * kMs; t <= 40 * kSec; t += 10 * kMs) {
    const Truth s = truth(t);
    const ImuInput imu = biased_imu(t - 10 * kMs, rng);
    f.predict(t, &imu, s.roll, s.pitch);
    if (t % (50 * kMs) == 0) {
      f.update_increment(0, true_increment(prev_frame, t), 16.27, true);
      f.take_clone(0);
      prev_frame = t;
      worst = std::max(worst, std::abs(angle_difference(f.yaw(), s.yaw)));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("without an absolute reference the translation does not turn the heading", "[fusion][filter][heading]") {
  // Exact increments: the odometer's own yaw is the truth. The filter's
  // yaw holds it while the IMU's prediction disagrees with the increments'
  // translation by the wandering offset ...
  const double held = worst_yaw_error(false);
  CHECK(held < 0.5 * kDeg);
  // ... where the coupled filter explained part of that disagreement as a
  // rotation (the reason the coupling is left out without the tracker).
  const double coupled = worst_yaw_error(true);
  CHECK(coupled > 2.0 * held);
}

TEST_CASE("an odometer-alone fusion holds the odometer's yaw when the gyro is biased", "[fusion][core][heading]") {
  estimation::fusion::FusionConfig c;
  for (bool& on : c.enabled) on = false;
  c.enabled[static_cast<std::size_t>(Source::ground_camera)] = true;
  FusionCore core(c);
  const Truth s0 = truth(0);
  core.initialise(0, s0.p, s0.yaw, s0.v);
  std::mt19937 rng(5);
  double worst = 0.0;
  TimeNs prev_frame = 0;
  bool referenced = true;
  for (TimeNs t = 10 * kMs; t <= 60 * kSec; t += 10 * kMs) {
    const Truth s = truth(t);
    core.push_imu(biased_imu(t, rng));
    core.push_attitude({t, s.roll, s.pitch, s.yaw});
    if (t % (50 * kMs) == 0) {
      core.push_ground_camera(true_increment(prev_frame, t));
      prev_frame = t;
    }
    const auto& e = core.step(t);
    referenced = referenced && core.filter().heading_reference();
    if (t > 1 * kSec) {
      const Truth sf = truth(e.t_filter);
      worst = std::max(worst, std::abs(angle_difference(core.filter().yaw(), sf.yaw)));
    }
  }
  // No tracker: the heading has no reference and follows the odometer's.
  CHECK_FALSE(core.filter().heading_reference());
  // A minute of a gyro that would drift 34 degrees: the yaw is held to the
  // odometer's (here the truth) within a few tenths of a degree.
  CHECK(worst < 0.3 * kDeg);
  CHECK(core.estimate().sources[static_cast<std::size_t>(Source::ground_camera)].rejected == 0);
}

TEST_CASE("with the tracker the heading is observable and a wrong start is corrected", "[fusion][core][heading]") {
  estimation::fusion::FusionConfig c;
  for (bool& on : c.enabled) on = false;
  c.enabled[static_cast<std::size_t>(Source::ground_camera)] = true;
  c.enabled[static_cast<std::size_t>(Source::tracker)] = true;
  c.initial.yaw_sigma = 0.1;
  FusionCore core(c);
  const Truth s0 = truth(0);
  core.initialise(0, s0.p, s0.yaw + 4.0 * kDeg, s0.v);  // the start's heading 4 degrees off
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  TimeNs prev_frame = 0;
  for (TimeNs t = 10 * kMs; t <= 40 * kSec; t += 10 * kMs) {
    const Truth s = truth(t);
    core.push_imu(biased_imu(t, rng));
    core.push_attitude({t, s.roll, s.pitch, s.yaw});
    if (t % (50 * kMs) == 0) {
      core.push_ground_camera(true_increment(prev_frame, t));
      prev_frame = t;
    }
    if (t % (100 * kMs) == 0) core.push_tracker({t, s.p + 0.005 * Eigen::Vector3d(n(rng), n(rng), n(rng)), 0.005});
    core.step(t);
  }
  CHECK(core.filter().heading_reference());
  const Truth sf = truth(core.filter().time());
  // Only the tracker can say the heading was wrong: relative sources alone
  // would keep the 4 degrees.
  CHECK(std::abs(angle_difference(core.filter().yaw(), sf.yaw)) < 0.5 * kDeg);
}
