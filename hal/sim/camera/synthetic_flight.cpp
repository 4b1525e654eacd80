#include "hal/sim/camera/synthetic_flight.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace hal::sim::camera {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;

Eigen::Matrix3d rot_rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Progress 0..1 with zero speed at both ends: constant acceleration over the
// first and last `ramp` seconds, constant speed between.
double progress(double t, double T, double ramp) {
  t = std::clamp(t, 0.0, T);
  const double v = 1.0 / (T - ramp);
  if (t < ramp) return 0.5 * v * t * t / ramp;
  if (t > T - ramp) return 1.0 - 0.5 * v * (T - t) * (T - t) / ramp;
  return 0.5 * v * ramp + v * (t - ramp);
}
}  // namespace

Eigen::Quaterniond FlightState::q() const { return Eigen::Quaterniond(rot_rpy(roll, pitch, yaw)); }

SyntheticFlight::SyntheticFlight(const FlightSpec& spec) : spec_(spec) {
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> u(0.0, 2.0 * kPi);
  for (double& p : phase_) p = u(rng);
}

Eigen::Vector4d SyntheticFlight::xyz_yaw(double t) const {
  const double T = spec_.duration_s;
  const double w = 2.0 * kPi;
  // Position-hold oscillation of a few cm at about 0.5 Hz: it tilts the
  // vehicle by 1-2 degrees, as a real quadrotor's attitude keeps moving.
  const double ox = 0.03 * std::sin(w * 0.45 * t + phase_[8]);
  const double oy = 0.03 * std::sin(w * 0.60 * t + phase_[9]);
  if (spec_.shape == FlightShape::hover) {
    // Within about 0.85 x 0.85 x 0.65 m: slow drifts with small corrections on top.
    const double x = 0.30 * std::sin(w * t / 19.0 + phase_[0]) + 0.12 * std::sin(w * t / 6.1 + phase_[1]);
    const double y = 0.30 * std::sin(w * t / 23.0 + phase_[2]) + 0.12 * std::sin(w * t / 7.3 + phase_[3]);
    const double z = 1.35 + 0.25 * std::sin(w * t / 29.0 + phase_[4]) + 0.07 * std::sin(w * t / 8.9 + phase_[5]);
    const double yaw = 0.6 * std::sin(w * t / 41.0 + phase_[6]) + 0.2 * std::sin(w * t / 13.0 + phase_[7]);
    return {x + ox, y + oy, z, yaw};
  }
  // Loops over the floor: a 4.8 x 3.0 m oval with wobbles, heading turning a
  // full circle per lap as in the real 1LoopDown flight; hovers at both ends.
  const double ramp = std::min(6.0, 0.2 * T);
  const double theta = 2.0 * kPi * spec_.loops * progress(t, T, ramp) - 0.5 * kPi;
  const double x = 2.4 * std::cos(theta) + 0.10 * std::sin(3.0 * theta + phase_[0]);
  const double y = 1.5 * std::sin(theta) + 0.08 * std::sin(2.0 * theta + phase_[1]);
  const double z = 1.45 + 0.28 * std::sin(w * t / 17.0 + phase_[2]) + 0.05 * std::sin(w * t / 5.3 + phase_[3]);
  const double yaw = theta + 0.5 * kPi + 0.15 * std::sin(w * t / 11.0 + phase_[4]);
  const double sr = std::clamp(std::min(t, T - t) / 2.0, 0.0, 1.0);
  const double rest = sr * sr * (3.0 - 2.0 * sr);  // no oscillation at rest at the ends
  return {x + rest * ox, y + rest * oy, z, yaw};
}

FlightState SyntheticFlight::at(double t) const {
  const double h = 1e-3;
  const Eigen::Vector4d a = xyz_yaw(t - h), b = xyz_yaw(t), c = xyz_yaw(t + h);
  FlightState s;
  s.p = b.head<3>();
  s.yaw = b[3];
  const Eigen::Vector3d acc = (a.head<3>() - 2.0 * b.head<3>() + c.head<3>()) / (h * h);
  auto tilt = [&](double tt, const Eigen::Vector3d& acc_w, double yaw) {
    // Thrust tilts toward the acceleration, plus a small hover wobble.
    const Eigen::Vector3d ab = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * acc_w;
    (void)tt;
    const double pitch = std::atan2(ab.x(), kG + acc_w.z());
    const double roll = std::atan2(-ab.y(), std::hypot(ab.x(), kG + acc_w.z()));
    return Eigen::Vector2d(roll, pitch);
  };
  const Eigen::Vector2d rp = tilt(t, acc, s.yaw);
  s.roll = rp[0];
  s.pitch = rp[1];
  // Body rates from the rotation at t +- h (tilt evaluated there too).
  auto R_at = [&](double tt) {
    const Eigen::Vector4d m = xyz_yaw(tt - h), n = xyz_yaw(tt), o = xyz_yaw(tt + h);
    const Eigen::Vector3d aa = (m.head<3>() - 2.0 * n.head<3>() + o.head<3>()) / (h * h);
    const Eigen::Vector2d r = tilt(tt, aa, n[3]);
    return rot_rpy(r[0], r[1], n[3]);
  };
  const Eigen::Matrix3d R0 = R_at(t - h), R1 = R_at(t + h);
  const Eigen::AngleAxisd d(R0.transpose() * R1);
  s.body_rate = d.axis() * d.angle() / (2.0 * h);
  const Eigen::Matrix3d R = rot_rpy(s.roll, s.pitch, s.yaw);
  s.specific_force = R.transpose() * (acc + Eigen::Vector3d(0.0, 0.0, kG));
  return s;
}

OnboardErrors::OnboardErrors(const OnboardErrorSpec& spec) : spec_(spec) {
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> u(0.0, 2.0 * kPi);
  for (double& p : phase_) p = u(rng);
}

Eigen::Vector3d OnboardErrors::attitude_error(double t) const {
  // Three slow sinusoids per axis (periods 9-31 s); equal amplitudes A give a
  // standard deviation of A * sqrt(3/2).
  const double a = spec_.tilt_wander_rad / std::sqrt(1.5);
  const double w = 2.0 * kPi;
  const double roll = spec_.roll_bias_rad + a * (std::sin(w * t / 9.0 + phase_[0]) + std::sin(w * t / 17.0 + phase_[1]) +
                                                 std::sin(w * t / 31.0 + phase_[2]));
  const double pitch = spec_.pitch_bias_rad + a * (std::sin(w * t / 11.0 + phase_[3]) +
                                                   std::sin(w * t / 19.0 + phase_[4]) + std::sin(w * t / 29.0 + phase_[5]));
  const double ay = spec_.yaw_wander_rad / std::sqrt(1.5);
  const double yaw = spec_.yaw_offset_rad + ay * (std::sin(w * t / 13.0 + phase_[6]) + std::sin(w * t / 23.0 + phase_[7]) +
                                                  std::sin(w * t / 37.0 + phase_[8]));
  return {roll, pitch, yaw};
}

}  // namespace hal::sim::camera
