#pragma once
// What the control loop knows about the vehicle: the estimate the estimation
// loop publishes (or, in simulation, the truth plus noise).
// World frame W: z up, floor at z = 0. Body B: x forward, y left, z up.
// Attitude: R = Rz(yaw) Ry(pitch) Rx(roll).
#include <Eigen/Core>
#include <cstdint>

#include "hal/time.hpp"

namespace msg {

// The latest state estimate (from the estimation loop, or simulated truth plus
// noise).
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

}  // namespace msg
