#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "estimation/vo/floor_geometry.hpp"
#include "estimation/vo/gyro_yaw.hpp"

using namespace estimation::vo;

TEST_CASE("The gyro heading increment of a pure body yaw rotation is that rotation") {
  const Eigen::Matrix3d d = Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CHECK(gyro_heading_increment(0.0, 0.0, d) == Approx(0.03));
}

TEST_CASE("The gyro heading increment equals the change of yaw of the whole attitude") {
  const Eigen::Matrix3d R0 = rotation_rpy(0.1, -0.15, 0.4);
  const Eigen::Matrix3d R1 = rotation_rpy(0.12, -0.1, 0.46);
  const Eigen::Matrix3d delta = R0.transpose() * R1;  // what the gyro integrates, body frame
  CHECK(gyro_heading_increment(0.1, -0.15, delta) == Approx(0.06).epsilon(1e-9));
}

TEST_CASE("rotation_from_rates integrates a constant rate exactly") {
  const Eigen::Vector3d w(0.1, -0.2, 0.5);
  const Eigen::Matrix3d R = rotation_from_rates(w, w, 0.05);
  const Eigen::Matrix3d expect = Eigen::AngleAxisd(w.norm() * 0.05, w.normalized()).toRotationMatrix();
  CHECK((R - expect).norm() < 1e-14);
}

TEST_CASE("The calibrator learns a gyro that reads 6.6 percent low with a bias") {
  GyroYawCalibrator cal;
  std::mt19937 gen(3);
  std::normal_distribution<double> noise(0.0, 0.001);
  const double dt = 0.05, bias = 0.004;  // rad/s
  for (int k = 0; k < 2000; ++k) {
    const double true_inc = 0.5 * std::sin(0.02 * k) * dt;  // turning back and forth
    const double gyro = 0.934 * true_inc - 0.934 * bias * dt;  // measured = 0.934 (true - bias)
    const double visual = true_inc + noise(gen);
    cal.observe(gyro, visual, 1e-6, 1e-8, dt);
  }
  CHECK(cal.scale() == Approx(1.0 / 0.934).epsilon(0.01));
  CHECK(cal.bias() == Approx(bias).margin(0.001));
  // The calibrated increment matches the true one.
  const double g = 0.934 * 0.02 - 0.934 * bias * dt;
  CHECK(cal.corrected(g, dt) == Approx(0.02).margin(2e-4));
}

TEST_CASE("The calibrator ignores a gross visual outlier") {
  GyroYawCalibrator cal;
  for (int k = 0; k < 50; ++k) cal.observe(0.01, 0.01, 1e-6, 1e-8, 0.05);
  const double before = cal.scale();
  cal.observe(0.01, 0.5, 1e-6, 1e-8, 0.05);
  CHECK(cal.scale() == before);
}
