#pragma once
// Smooth synthetic flights for the rendered sequences DS2-DS4 (the real sFly
// 2LoopsDown, 3LoopsDown and hoveringDown logs are not here), and the error
// model of the vehicle's onboard attitude, sized like the real 1LoopDown log's:
// roll and pitch biased by -2.3 and -1.7 degrees with 1.3 degrees of slow
// wander, yaw (magnetic) off by 0.2 rad and wandering, gyro reading 6.6 % low.
//
// Frames: W z up, B x forward, y left, z up; R_WB = Rz(yaw) Ry(pitch) Rx(roll).
// Roll and pitch follow from the horizontal acceleration (a quadrotor tilts
// its thrust), so the images, the IMU and the attitude agree.
#include <Eigen/Geometry>
#include <cstdint>

namespace hal::sim::camera {

struct FlightState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();       // m, W
  double roll = 0.0, pitch = 0.0, yaw = 0.0;         // rad
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();      // rad/s, B
  Eigen::Vector3d specific_force = Eigen::Vector3d::Zero(); // m/s^2, B (+g on z in hover)
  Eigen::Quaterniond q() const;
};

enum class FlightShape { loops, hover };

struct FlightSpec {
  FlightShape shape = FlightShape::loops;
  int loops = 1;               // loops: laps of the hold-floor circuit
  double duration_s = 60.0;
  std::uint64_t seed = 1;
};

class SyntheticFlight {
 public:
  explicit SyntheticFlight(const FlightSpec& spec);
  FlightState at(double t) const;  // t in [0, duration]
  const FlightSpec& spec() const { return spec_; }

 private:
  Eigen::Vector4d xyz_yaw(double t) const;  // position and yaw; the rest is derived
  FlightSpec spec_;
  double phase_[10];
};

// Onboard sensor errors as functions of time (deterministic for a seed).
struct OnboardErrorSpec {
  double roll_bias_rad = -2.3 * 3.14159265358979 / 180.0;
  double pitch_bias_rad = -1.7 * 3.14159265358979 / 180.0;
  double tilt_wander_rad = 1.3 * 3.14159265358979 / 180.0;  // standard deviation of the slow wander
  double yaw_offset_rad = 0.2;
  double yaw_wander_rad = 0.15;
  double gyro_scale = 0.934;                 // measured / true
  double gyro_bias_rad_s = 0.004;
  double gyro_noise_rad_s = 0.01;            // per sample
  double accel_noise_m_s2 = 0.05;            // per sample
  double height_noise_m = 0.005;
  std::uint64_t seed = 7;
};

class OnboardErrors {
 public:
  explicit OnboardErrors(const OnboardErrorSpec& spec);
  // Error added to the true roll, pitch, yaw at time t.
  Eigen::Vector3d attitude_error(double t) const;
  const OnboardErrorSpec& spec() const { return spec_; }

 private:
  OnboardErrorSpec spec_;
  double phase_[9];
};

}  // namespace hal::sim::camera
