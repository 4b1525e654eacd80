#pragma once
// Cascaded position and velocity controller for a vehicle whose low-level
// autopilot tracks roll, pitch, yaw rate and collective thrust (the AscTec
// ARM7). Position error -> velocity command (limited horizontally and in
// climb/descent rate) -> acceleration command with the reference acceleration
// (plus the drag of the reference velocity) as feed-forward and an integral
// term with anti-windup -> thrust vector, tilt-limited -> roll, pitch in the
// yaw frame and thrust scaled by the estimated hover thrust. step() neither
// allocates nor blocks.
#include <Eigen/Core>

#include "control/position/reference_generator.hpp"
#include "hal/msg/estimate.hpp"
#include "hal/msg/setpoint.hpp"

namespace control {

inline constexpr double kGravity = 9.81;  // [m/s^2]

struct PositionControllerConfig {
  double kp_xy = 1.2, kp_z = 1.5;            // position -> velocity [1/s]
  double kv_xy = 2.4, kv_z = 3.0;            // velocity -> acceleration [1/s]
  double ki_xy = 0.4, ki_z = 0.6;            // position error integral [1/s^2]
  // Linear (rotor and body) drag per unit mass, fed forward on the reference
  // velocity so that cruising needs no steady position error [1/s].
  double drag_ff_xy = 0.3, drag_ff_z = 0.4;
  double integral_limit_xy = 1.5;            // [m/s^2] of acceleration
  double integral_limit_z = 2.0;             // [m/s^2]
  double max_speed_xy = 2.0;                 // velocity command limit [m/s]
  double max_climb_rate = 1.0;               // [m/s]
  double max_descent_rate = 0.8;             // [m/s]
  double max_tilt = 0.45;                    // [rad] (about 26 degrees)
  double min_thrust = 0.08, max_thrust = 0.9;  // fractions of full scale while flying
  double yaw_gain = 1.5;                     // [1/s]
  double max_yaw_rate = 1.0;                 // [rad/s]
  double hover_thrust = 0.5;                 // initial hover-thrust guess, fraction
  double hover_min = 0.2, hover_max = 0.8;   // plausible range of the estimate
  double hover_gain = 0.4;                   // hover estimate time constant^-1 [1/s]
  double accel_filter_tau = 0.15;            // vertical acceleration from velocity [s]
};

struct ControllerStatus {
  Eigen::Vector3d accel_command = Eigen::Vector3d::Zero();  // before tilt limiting [m/s^2]
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();       // [m/s^2]
  double hover_thrust = 0;
  bool saturated = false;  // tilt, thrust or integral limit active this step
};

class PositionController {
 public:
  explicit PositionController(const PositionControllerConfig& cfg = {});

  const PositionControllerConfig& config() const { return cfg_; }

  // integrate: false on the ground (before lift-off and after touchdown), so
  // neither the integral nor the hover estimate learn from floor contact.
  msg::AttitudeThrustSetpoint step(const Reference& ref, const msg::VehicleEstimate& est, double dt, bool integrate);

  // Clears the integral; the hover estimate is kept (it is a property of the vehicle).
  void reset_integral() { integral_.setZero(); }
  double hover_thrust() const { return hover_; }
  void set_hover_thrust(double h) { hover_ = h; }
  const ControllerStatus& status() const { return status_; }

 private:
  void update_hover(const msg::VehicleEstimate& est, double dt);

  PositionControllerConfig cfg_;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  double hover_;
  double last_thrust_ = 0;
  double last_vz_ = 0;
  double az_filtered_ = 0;
  bool have_last_ = false;
  ControllerStatus status_;
};

}  // namespace control
