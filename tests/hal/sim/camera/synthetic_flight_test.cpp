#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "firmware/sim/sim_description.hpp"
#include "hal/replay/interpolation.hpp"
#include "hal/replay/sfly.hpp"
#include "hal/sim/camera/sequence.hpp"
#include "hal/sim/camera/synthetic_flight.hpp"
#include "tests/support/skip.hpp"

using namespace hal::sim::camera;
constexpr double kPi = std::numbers::pi;

namespace {
// Sequence options with the vehicle description's camera.
SequenceOptions vehicle_camera(SequenceOptions o) {
  o.camera = firmware::sim::simulated_camera(firmware::builtin_vehicle());
  return o;
}
}  // namespace

TEST_CASE("a hovering flight stays within a 1 m cube") {
  const SyntheticFlight f({FlightShape::hover, 0, 102.0, 4});
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (double t = 0; t <= 102.0; t += 0.05) {
    lo = lo.cwiseMin(f.at(t).p);
    hi = hi.cwiseMax(f.at(t).p);
  }
  CHECK((hi - lo).maxCoeff() < 1.0);
  CHECK((hi - lo).minCoeff() > 0.3);  // it does move
  CHECK(lo.z() > 0.9);
}

TEST_CASE("a loop flight turns its heading a full circle per lap and starts and ends at rest") {
  const SyntheticFlight f({FlightShape::loops, 3, 120.0, 2});
  double total = 0.0;
  double prev = f.at(0).yaw;
  for (double t = 0.05; t <= 120.0; t += 0.05) {
    const double y = f.at(t).yaw;
    total += std::remainder(y - prev, 2 * kPi);
    prev = y;
  }
  CHECK(total == Approx(3 * 2 * kPi).margin(0.1));
  const double v0 = (f.at(0.01).p - f.at(0.0).p).head<2>().norm() / 0.01;  // horizontal
  CHECK(v0 < 0.01);
}

TEST_CASE("attitude, body rates and specific force of a synthetic flight agree with its motion") {
  const SyntheticFlight f({FlightShape::loops, 2, 84.0, 9});
  for (double t : {10.0, 33.3, 61.7}) {
    const FlightState s = f.at(t);
    // Yaw rate from the Euler angles matches the body rates' Euler conversion.
    const double h = 1e-3;
    const double yaw_rate = std::remainder(f.at(t + h).yaw - f.at(t - h).yaw, 2 * kPi) / (2 * h);
    const Eigen::Vector3d w = s.body_rate;
    const double euler_yaw_rate = (w.y() * std::sin(s.roll) + w.z() * std::cos(s.roll)) / std::cos(s.pitch);
    CHECK(euler_yaw_rate == Approx(yaw_rate).margin(1e-3));
    // Thrust along body z: the specific force has no horizontal body component.
    CHECK(std::abs(s.specific_force.x()) < 0.02);
    CHECK(std::abs(s.specific_force.y()) < 0.02);
    CHECK(s.specific_force.z() > 9.0);
  }
}

TEST_CASE("onboard attitude errors have the real log's bias and spread") {
  const OnboardErrors e(OnboardErrorSpec{});
  double sr = 0, sp = 0, sr2 = 0;
  int n = 0;
  for (double t = 0; t < 600.0; t += 0.1, ++n) {
    const Eigen::Vector3d a = e.attitude_error(t);
    sr += a.x();
    sp += a.y();
    sr2 += a.x() * a.x();
  }
  const double mr = sr / n, mp = sp / n;
  const double sdr = std::sqrt(sr2 / n - mr * mr);
  CHECK(mr * 180 / kPi == Approx(-2.3).margin(0.2));
  CHECK(mp * 180 / kPi == Approx(-1.7).margin(0.2));
  CHECK(sdr * 180 / kPi == Approx(1.3).margin(0.2));
}

TEST_CASE("a synthetic sequence's camera poses are the ground truth through T_BS") {
  SequenceOptions o;
  o.camera = firmware::sim::simulated_camera(firmware::builtin_vehicle());
  o.name = "DS2";
  o.frames = 30;
  o.first_frame = 200;
  const auto plan = plan_sequence(o, nullptr);
  REQUIRE(plan.ok());
  const auto& p = plan.value();
  REQUIRE(p.frames.size() == 30);
  REQUIRE(p.dataset.frames.size() == 30);
  CHECK(p.dataset.frames[1].t - p.dataset.frames[0].t == 50'000'000);
  for (std::size_t k = 0; k < 30; k += 7) {
    const auto gt = hal::replay::pose_at(p.dataset.groundtruth, p.dataset.frames[k].t);
    REQUIRE(gt);
    Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
    T_WB.linear() = gt->q.toRotationMatrix();
    T_WB.translation() = gt->p;
    const Eigen::Isometry3d T_WC = T_WB * p.dataset.camera.T_BS;
    CHECK((T_WC.matrix() - p.frames[k].exposure[0].matrix()).norm() < 1e-6);
    // The onboard roll is the true roll plus the error model (bias about -2.3 deg).
    const auto att = hal::replay::attitude_at(p.dataset.attitude, p.dataset.frames[k].t);
    REQUIRE(att);
    const double droll = att->roll - hal::replay::rpy_from_quaternion(gt->q)[0];
    CHECK(std::abs(droll) < 0.1);
  }
  CHECK(paper_frame_count("DS3") == 2401);
  CHECK_FALSE(plan_sequence(vehicle_camera(SequenceOptions{"DS9", 10}), nullptr).ok());
}

TEST_CASE("DS1 follows the real sFly flight with its onboard streams") {
  const std::string dir = MAV_SFLY_DIR;
  if (!std::filesystem::exists(dir + "/imu_1loopDown.txt")) MAV_SKIP("no sFly log at " + dir);
  const auto log = hal::replay::read_sfly(dir, "1loopDown");
  REQUIRE(log.ok());
  const auto plan = plan_sequence(vehicle_camera(SequenceOptions{}), &log.value());
  REQUIRE(plan.ok());
  const auto& d = plan.value().dataset;
  CHECK(d.frames.size() == 641);
  CHECK(d.frames.back().t - d.frames.front().t == 640 * 50'000'000LL);
  CHECK(d.attitude.size() == 6402);  // the real onboard attitude, every sample
  CHECK(d.imu.size() == 6402);
  CHECK(d.attitude[100].roll == log.value().attitude[100].roll);
  CHECK(std::abs(d.height[100].height - log.value().groundtruth[100].p.z()) < 0.03);
  CHECK_FALSE(plan_sequence(vehicle_camera(SequenceOptions{}), nullptr).ok());  // DS1 needs the log
}

TEST_CASE("consecutive rendered frames agree with their poses to a few hundredths of a pixel") {
  // OpenCV's pyramidal LK on two frames of a moving, rotating, tilting flight,
  // against the flow the ground-truth poses predict through the camera model.
  SequenceOptions o;
  o.camera = firmware::sim::simulated_camera(firmware::builtin_vehicle());
  o.name = "DS2";
  o.frames = 2;
  o.first_frame = 300;
  o.noise_sigma = 0.0;
  o.vignetting = 0.0;
  o.exposure_wander = 0.0;
  const auto plan = plan_sequence(o, nullptr);
  REQUIRE(plan.ok());
  const auto& p = plan.value();
  auto tex = std::make_shared<FloorTexture>(make_synthetic_texture(1024, 8), 0.0025);
  const FloorRenderer r(p.camera, tex);
  cv::Mat i0, i1;
  r.render(p.frames[0].exposure, p.frames[0].effects, i0);
  r.render(p.frames[1].exposure, p.frames[1].effects, i1);
  std::vector<cv::Point2f> p0, p1;
  std::vector<std::uint8_t> status;
  std::vector<float> err;
  cv::goodFeaturesToTrack(i0, p0, 150, 0.01, 10, cv::noArray(), 5);
  cv::calcOpticalFlowPyrLK(i0, i1, p0, p1, status, err, cv::Size(21, 21), 3);
  const Eigen::Isometry3d T0 = p.frames[0].exposure[0], T1 = p.frames[1].exposure[0];
  std::vector<double> e;
  double moved = 0.0;
  for (std::size_t i = 0; i < p0.size(); ++i) {
    if (status[i] == 0) continue;
    const Eigen::Vector2d xn = undistort_pixel(p.camera, {static_cast<double>(p0[i].x), static_cast<double>(p0[i].y)});
    const Eigen::Vector3d dir = T0.linear() * Eigen::Vector3d(xn.x(), xn.y(), 1.0);
    const Eigen::Vector3d P = T0.translation() + (-T0.translation().z() / dir.z()) * dir;
    const Eigen::Vector2d q = project(p.camera, T1.inverse() * P);
    const Eigen::Vector2d a(static_cast<double>(p0[i].x), static_cast<double>(p0[i].y));
    const Eigen::Vector2d b(static_cast<double>(p1[i].x), static_cast<double>(p1[i].y));
    e.push_back((q - b).norm());
    moved += (q - a).norm();
  }
  REQUIRE(e.size() > 100);
  std::sort(e.begin(), e.end());
  CHECK(moved / static_cast<double>(e.size()) > 3.0);  // the camera did move
  CHECK(e[e.size() / 2] < 0.08);
  CHECK(e[e.size() * 9 / 10] < 0.2);
}
