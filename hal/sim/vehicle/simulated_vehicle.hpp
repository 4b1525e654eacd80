#pragma once
// A simulated AscTec Pelican in a ship's cargo hold, for closed-loop flights
// on the virtual clock.
//
// - Rigid body, 1.2 kg with payload, 0.25 m collision radius (50 cm across),
//   four 10-inch rotors lumped into one collective thrust with a first-order
//   motor lag and a maximum that falls with the battery's loaded voltage
//   (available thrust ~ V^2).
// - The ARM7 low-level loop: consumes CTRL_INPUT as the LL reads it (decoded
//   by drivers::asctec::from_ctrl_input with the vehicle description's
//   scaling, in firmware/sim: the same wire values, quantisation and signs as
//   on the vehicle), tracks roll and pitch with a second-order response (natural frequency, damping,
//   rate limit) and yaw rate with a first-order lag. Without a command for
//   command_timeout_s while flying it does what the AscTec autopilot does when
//   the serial link goes quiet: levels and descends at a fixed rate on its own
//   height sensor, and stops the motors on the floor. Its motors start and
//   stop with the sticks, as from the RC (minimum thrust, yaw full negative
//   to start, full positive to stop, held for motor_stick_s, neutral between
//   two toggles); running motors at minimum thrust idle.
// - The safety pilot's serial-enable switch (set_serial_enabled): while it is
//   off the ARM7 ignores serial commands and the pilot flies; the pilot here
//   levels the vehicle and holds its height.
// - Linear drag against the air, which moves with the wind: a mean, scheduled
//   gusts, and Ornstein-Uhlenbeck turbulence.
// - The hold: an axis-aligned box, walls, ceiling and floor. Touching a wall or
//   the ceiling, or hitting the floor faster than hard_landing_speed, is a
//   collision and is reported; slower floor contact is ground contact (the
//   vehicle sits, takes off and lands).
// - Sensor noise on what measure() returns; deterministic for a seed.
// advance_to() integrates in fixed sub-steps, without allocation.
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "hal/kit/random.hpp"
#include "hal/time.hpp"

namespace hal::sim {

// A CTRL_INPUT as the ARM7 has decoded it, in the project's frame.
struct AttitudeTargets {
  double roll = 0, pitch = 0;  // [rad]
  double yaw_rate = 0;         // [rad/s]
  double thrust = 0;           // 0..1 of full thrust (clamped)
  bool thrust_enabled = false; // the thrust ctrl bit
  // The sticks as sent, for the motor start/stop: yaw -1..1 of full
  // deflection, and whether yaw was enabled.
  double yaw_stick = 0;
  bool yaw_enabled = false;
};

struct AirframeParams {
  double mass = 1.2;                 // [kg]
  double radius = 0.25;              // [m], for collisions
  double max_thrust = 24.0;          // all rotors at full command and nominal voltage [N]
  double motor_tau = 0.05;           // [s]
  double drag_xy = 0.35, drag_z = 0.5;  // linear drag [N/(m/s)]
};

// The ARM7's attitude loop (its command scaling is the vehicle description's).
struct AutopilotParams {
  double attitude_omega = 12.0;     // natural frequency of roll/pitch tracking [rad/s]
  double attitude_zeta = 0.8;
  double max_attitude_rate = 3.5;   // [rad/s]
  double yaw_rate_tau = 0.1;        // [s]
  double command_timeout_s = 0.3;   // then the emergency descent
  double emergency_descent_rate = 0.5;  // [m/s]
  double motor_stick_s = 0.25;        // a start or stop stick held this long toggles the motors
  double motor_stick_yaw = 0.93;      // |yaw stick| at or beyond this (of full deflection) is the full stick
  double motor_stick_thrust = 0.012;  // thrust at or below this (of full) is the minimum
  double idle_thrust_fraction = 0.04; // running motors at minimum thrust
};

struct BatteryParams {
  double v_full = 12.6, v_empty = 10.5;  // open-circuit voltage at 100 % and 0 % [V]
  double v_nominal = 12.0;               // voltage at which max_thrust is given [V]
  double capacity_ah = 6.0;
  double internal_resistance = 0.04;     // [ohm]
  double hover_current = 11.0;           // at hover thrust, nominal voltage [A]
  double avionics_current = 1.0;         // [A]
  double initial_charge = 1.0;           // state of charge 0..1
};

struct HoldParams {
  Eigen::Vector3d min = Eigen::Vector3d(0, 0, 0);     // floor at z = 0
  Eigen::Vector3d max = Eigen::Vector3d(20, 15, 12);  // walls and ceiling [m]
  double hard_landing_speed = 1.0;  // floor contact faster than this is a collision [m/s]
};

struct WindGust {
  double start_s = 0, duration_s = 0;  // since the simulation's start
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();  // added to the mean wind [m/s]
};

struct DisturbanceParams {
  Eigen::Vector3d mean_wind = Eigen::Vector3d::Zero();  // [m/s]
  double turbulence_sigma = 0;  // per horizontal axis [m/s]; vertical a third of it
  double turbulence_tau = 2.0;  // [s]
  static constexpr int kMaxGusts = 8;
  std::array<WindGust, kMaxGusts> gusts{};
  int gust_count = 0;
  // Measurement noise (1 sigma).
  double position_sigma = 0.02;  // [m]
  double velocity_sigma = 0.03;  // [m/s]
  double attitude_sigma = 0.004; // [rad]
  double height_sigma = 0.01;    // [m]
};

struct SimVehicleConfig {
  AirframeParams airframe;
  AutopilotParams autopilot;
  BatteryParams battery;
  HoldParams hold;
  DisturbanceParams disturbance;
  TimeNs substep = 1 * kNsPerMs;
};

struct TruthState {
  TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double roll = 0, pitch = 0, yaw = 0;
  double roll_rate = 0, pitch_rate = 0, yaw_rate = 0;
  double thrust = 0;        // actual collective thrust [N]
  bool motors_on = false;
  bool on_ground = true;
  bool emergency = false;   // the autopilot's own descent after losing commands
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();
};

struct Measurement {
  TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double roll = 0, pitch = 0, yaw = 0;
  double height = 0;           // laser, above the floor
  double battery_voltage = 0;  // loaded, as LL_STATUS reports it
};

enum class Surface : std::uint8_t { floor, ceiling, wall_x_min, wall_x_max, wall_y_min, wall_y_max };
const char* to_string(Surface s);

struct Collision {
  TimeNs t = 0;
  Surface surface = Surface::floor;
  double speed = 0;  // normal speed at impact [m/s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

class SimulatedVehicle {
 public:
  static constexpr int kMaxCollisions = 64;

  SimulatedVehicle(const SimVehicleConfig& cfg, std::uint64_t seed, TimeNs start = 0);

  // Sets the vehicle down on the floor at (x, y), motors off.
  void place_on_floor(double x, double y, double yaw);

  // A command as received at time t (the simulated serial link's delivery).
  void command(const AttitudeTargets& c, TimeNs t);
  // The safety pilot's serial-enable switch (on at the start).
  void set_serial_enabled(bool on, TimeNs t);
  // The LL's emergency stop (">*>me"): the motors off at once, wherever the vehicle is.
  void stop_motors() { s_.motors_on = false; }
  bool serial_enabled() const { return serial_enabled_; }
  // Integrates to t in fixed sub-steps (a t in the past does nothing).
  void advance_to(TimeNs t);

  const TruthState& truth() const { return s_; }
  // Truth plus sensor noise at the current time.
  Measurement measure();

  double battery_voltage() const { return v_loaded_; }
  double state_of_charge() const { return soc_; }
  double battery_current() const { return current_; }  // drawn from the battery [A]
  void set_state_of_charge(double soc) { soc_ = soc; }
  double max_floor_impact_speed() const { return max_floor_impact_; }

  int collision_count() const { return collision_count_; }  // may exceed kMaxCollisions
  const Collision& collision(int i) const { return collisions_[static_cast<std::size_t>(i)]; }
  int wall_collision_count() const;  // walls and ceiling only

  DisturbanceParams& disturbance() { return cfg_.disturbance; }
  const SimVehicleConfig& config() const { return cfg_; }
  // The hover thrust fraction at the current battery voltage.
  double hover_fraction() const;

 private:
  void substep(double dt);
  Eigen::Vector3d wind_at(double t_s, double dt);
  void record(Surface s, double speed);
  double gaussian() noexcept { return rng_.normal(); }

  SimVehicleConfig cfg_;
  TruthState s_;
  TimeNs start_;
  AttitudeTargets cmd_{};
  TimeNs last_cmd_t_ = -1;
  bool ever_commanded_ = false;
  bool serial_enabled_ = true;
  double motor_stick_held_s_ = 0;  // how long the current start/stop stick has been held
  bool stick_was_neutral_ = true;  // since the last toggle
  double soc_;
  double v_loaded_;
  double current_ = 0;
  Eigen::Vector3d turbulence_ = Eigen::Vector3d::Zero();
  double emergency_ground_s_ = 0;
  std::array<Collision, kMaxCollisions> collisions_{};
  int collision_count_ = 0;
  std::uint8_t in_contact_ = 0;  // bit per Surface: in contact since the last step
  double max_floor_impact_ = 0;
  kit::Random rng_;  // the same sequence on every platform
};

}  // namespace hal::sim
