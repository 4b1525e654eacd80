#pragma once
// The error models of what the vehicle measures about itself, from its truth:
// one copy for the simulation that hands samples to the estimation loop
// directly (firmware/sim/sim_sensors) and for the simulated world whose
// AscTec emulator reports them over the wire (hal/sim/world).
//
//   AutopilotSensors: the AscTec's IMU_CALCDATA. The IMU is the specific
//     force R^T (a + g e_z) (a: the truth's acceleration since the previous
//     sample) and the body rates, with white noise and a fixed bias drawn
//     once; the attitude is the truth plus a slowly wandering roll/pitch
//     error (Ornstein-Uhlenbeck, about 1 degree as in the real 1LoopDown log),
//     a compass error (OU) and white noise.
//   PressureHeight: BaroSpec's model (an arbitrary zero, a random-walk bias,
//     white noise).
//   OpticalTracker: TrackerSpec's model (sigma per axis, a latency drawn per
//     fix, lost packets, occlusions of random length); every draw happens on
//     every tick, so one probability's change does not reshuffle the rest.
//
// Deterministic for a seed on every platform (hal::kit::Random). Fixed-size:
// no allocation.
#include <cstdint>

#include <Eigen/Core>

#include "hal/sim/laser/sensor_streams.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"
#include "hal/kit/random.hpp"
#include "hal/time.hpp"

namespace hal::sim {

struct AutopilotSensorParams {
  double accel_noise = 0.05;    // [m/s^2] white, per sample
  double gyro_noise = 0.005;    // [rad/s] white, per sample
  double accel_bias = 0.05;     // [m/s^2] per axis, drawn once in +-
  double gyro_bias = 0.0005;    // [rad/s] per axis, drawn once in +-
  // The autopilot's roll/pitch error: Ornstein-Uhlenbeck, stationary sigma and correlation time.
  double tilt_error = 0.0175;   // [rad] (1 degree)
  double tilt_error_tau_s = 20.0;
  double attitude_noise = 0.002;  // [rad] white
  double yaw_error = 0.05;        // [rad] compass, OU sigma
  double yaw_error_tau_s = 60.0;
};

struct AutopilotReading {
  TimeNs t = 0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  // yaw in (-pi, pi]
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();  // body rates [rad/s]
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();   // specific force, body [m/s^2]
};

class AutopilotSensors {
 public:
  AutopilotSensors(const AutopilotSensorParams& params, std::uint64_t seed);
  // The reading at s.t; `dt`: the time since the previous reading (the OU
  // errors' step).
  AutopilotReading sample(const TruthState& s, double dt);
  double roll_error() const { return roll_error_; }
  double pitch_error() const { return pitch_error_; }
  double yaw_error() const { return yaw_error_; }

 private:
  AutopilotSensorParams p_;
  hal::kit::Random rng_;
  Eigen::Vector3d accel_bias_, gyro_bias_;
  double roll_error_ = 0.0, pitch_error_ = 0.0, yaw_error_ = 0.0;
  Eigen::Vector3d prev_velocity_ = Eigen::Vector3d::Zero();
  TimeNs prev_t_ = -1;
};

class PressureHeight {
 public:
  PressureHeight(const laser::BaroSpec& spec, std::uint64_t seed);
  // The height at s.t; `dt`: the time since the previous sample (the bias's random walk).
  double sample(const TruthState& s, double dt);
  double zero() const { return zero_; }

 private:
  laser::BaroSpec spec_;
  hal::kit::Random rng_;
  double zero_ = 0.0, bias_ = 0.0;
};

struct TrackerFix {
  TimeNs t = 0;        // the measurement's time
  TimeNs arrival = 0;  // when it reaches the vehicle (non-decreasing)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double sigma = 0.0;  // [m] per axis
};

struct TrackerCounts {
  std::uint64_t fixes = 0, lost_packets = 0, occlusions = 0, lost_by_fault = 0;
};

class OpticalTracker {
 public:
  OpticalTracker(const laser::TrackerSpec& spec, std::uint64_t seed);
  // One tick of the tracker at s.t; true and `out` when a fix is sent.
  // `lost`: the tracker has lost the vehicle (a fault): no fix.
  bool sample(const TruthState& s, bool lost, TrackerFix& out);
  const TrackerCounts& counts() const { return counts_; }
  const laser::TrackerSpec& spec() const { return spec_; }

 private:
  laser::TrackerSpec spec_;
  hal::kit::Random rng_;
  TimeNs occluded_until_ = -1, last_arrival_ = 0;
  TrackerCounts counts_;
};

}  // namespace hal::sim
