#pragma once
// What the control loop knows about the vehicle, and what it commands.
// World frame W: z up, floor at z = 0. Body B: x forward, y left, z up.
// Attitude: R = Rz(yaw) Ry(pitch) Rx(roll).
#include <Eigen/Core>
#include <cstdint>

#include "hal/time.hpp"

namespace control {

inline constexpr double kGravity = 9.81;  // [m/s^2]

// The latest state estimate (from the estimation loop, or simulated truth plus
// noise until that loop exists).
struct VehicleEstimate {
  hal::TimeNs stamp = 0;  // when the estimate was valid (measurement time)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // W [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // W [m/s]
  double roll = 0, pitch = 0, yaw = 0;                 // [rad]
  bool position_valid = false;
  double position_sigma = 0;  // 1-sigma horizontal uncertainty [m]
  double height = 0;          // above the floor, from the laser's mirror beams [m]
  bool height_valid = false;
  // The estimator increments reset_count when its position jumps (odometer
  // switch, loop closure); reset_delta is that jump (new minus old).
  std::uint32_t reset_count = 0;
  Eigen::Vector3d reset_delta = Eigen::Vector3d::Zero();
};

// What goes to the low-level autopilot, in SI (firmware/attitude_command.hpp and
// drivers/asctec's to_ctrl_input put it on CTRL_INPUT, with the vehicle
// description's scaling).
struct AttitudeThrustSetpoint {
  double roll = 0;      // [rad]
  double pitch = 0;     // [rad]
  double yaw_rate = 0;  // [rad/s]
  double thrust = 0;    // collective thrust as a fraction of full scale, 0..1
  bool motors_on = false;
};

}  // namespace control
