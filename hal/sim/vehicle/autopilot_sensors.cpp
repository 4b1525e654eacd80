#include "hal/sim/vehicle/autopilot_sensors.hpp"

#include "hal/kit/angles.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace hal::sim {

namespace {
constexpr double kG = 9.81;

// One Ornstein-Uhlenbeck step of stationary standard deviation sigma.
double ou_step(double x, double sigma, double tau_s, double dt, double unit) {
  if (sigma <= 0.0 || tau_s <= 0.0) return 0.0;
  const double a = std::exp(-dt / tau_s);
  return a * x + sigma * std::sqrt(1.0 - a * a) * unit;
}
}  // namespace

AutopilotSensors::AutopilotSensors(const AutopilotSensorParams& params, std::uint64_t seed)
    : p_(params), rng_{seed} {
  for (int i = 0; i < 3; ++i) {
    accel_bias_[i] = p_.accel_bias * (2.0 * rng_.uniform_nonzero() - 1.0);
    gyro_bias_[i] = p_.gyro_bias * (2.0 * rng_.uniform_nonzero() - 1.0);
  }
  roll_error_ = p_.tilt_error * rng_.normal();
  pitch_error_ = p_.tilt_error * rng_.normal();
  yaw_error_ = p_.yaw_error * rng_.normal();
}

AutopilotReading AutopilotSensors::sample(const TruthState& s, double dt) {
  roll_error_ = ou_step(roll_error_, p_.tilt_error, p_.tilt_error_tau_s, dt, rng_.normal());
  pitch_error_ = ou_step(pitch_error_, p_.tilt_error, p_.tilt_error_tau_s, dt, rng_.normal());
  yaw_error_ = ou_step(yaw_error_, p_.yaw_error, p_.yaw_error_tau_s, dt, rng_.normal());

  AutopilotReading out;
  out.t = s.t;
  out.roll = s.roll + roll_error_ + p_.attitude_noise * rng_.normal();
  out.pitch = s.pitch + pitch_error_ + p_.attitude_noise * rng_.normal();
  out.yaw = hal::kit::wrap_angle(s.yaw + yaw_error_ + p_.attitude_noise * rng_.normal());

  // Acceleration over the last interval; specific force in the body frame.
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  if (prev_t_ >= 0 && s.t > prev_t_) acc = (s.velocity - prev_velocity_) / to_seconds(s.t - prev_t_);
  prev_velocity_ = s.velocity;
  prev_t_ = s.t;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(s.pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(s.roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d f = R.transpose() * (acc + Eigen::Vector3d(0, 0, kG));
  // Body rates from the Euler angle rates (R = Rz Ry Rx).
  const double sr = std::sin(s.roll), cr = std::cos(s.roll), sp = std::sin(s.pitch), cp = std::cos(s.pitch);
  const Eigen::Vector3d w(s.roll_rate - sp * s.yaw_rate, cr * s.pitch_rate + sr * cp * s.yaw_rate,
                          -sr * s.pitch_rate + cr * cp * s.yaw_rate);
  for (int i = 0; i < 3; ++i) {  // acc then gyro per axis: the draws' order is part of the seed's sequence
    out.acc[i] = f[i] + accel_bias_[i] + p_.accel_noise * rng_.normal();
    out.gyro[i] = w[i] + gyro_bias_[i] + p_.gyro_noise * rng_.normal();
  }
  return out;
}

PressureHeight::PressureHeight(const laser::BaroSpec& spec, std::uint64_t seed) : spec_(spec), rng_{seed} {
  zero_ = spec_.zero_range * (2.0 * rng_.uniform_nonzero() - 1.0);
}

double PressureHeight::sample(const TruthState& s, double dt) {
  bias_ += spec_.drift * std::sqrt(dt / 60.0) * rng_.normal();
  const double noise = spec_.noise * rng_.normal();
  return s.position.z() + zero_ + bias_ + noise;
}

OpticalTracker::OpticalTracker(const laser::TrackerSpec& spec, std::uint64_t seed) : spec_(spec), rng_{seed} {}

bool OpticalTracker::sample(const TruthState& s, bool lost, TrackerFix& out) {
  const TimeNs t = s.t;
  const double occ_draw = rng_.uniform_nonzero(), occ_len = rng_.uniform_nonzero(), loss_draw = rng_.uniform_nonzero(),
               lat_draw = rng_.uniform_nonzero();
  // Drawn in written order (the order of a call's arguments is unspecified).
  const double nx = rng_.normal(), ny = rng_.normal(), nz = rng_.normal();
  const Eigen::Vector3d n(nx, ny, nz);
  const double p_occlusion = spec_.occlusions_per_minute / 60.0 / spec_.rate_hz;
  if (t >= occluded_until_ && occ_draw < p_occlusion) {
    ++counts_.occlusions;
    occluded_until_ =
        t + from_seconds(spec_.occlusion_min_s + occ_len * (spec_.occlusion_max_s - spec_.occlusion_min_s));
  }
  if (t < occluded_until_) return false;
  if (loss_draw < spec_.packet_loss) {
    ++counts_.lost_packets;
    return false;
  }
  if (lost) {
    ++counts_.lost_by_fault;
    return false;
  }
  const double latency = spec_.latency_min_s + lat_draw * (spec_.latency_max_s - spec_.latency_min_s);
  const TimeNs arrival = std::max(t + from_seconds(latency), last_arrival_);
  last_arrival_ = arrival;
  out.t = t;
  out.arrival = arrival;
  out.position = s.position + spec_.sigma * n;
  out.sigma = spec_.sigma;
  ++counts_.fixes;
  return true;
}

}  // namespace hal::sim
