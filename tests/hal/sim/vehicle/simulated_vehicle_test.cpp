#include <catch2/catch.hpp>
#include <cmath>

#include "hal/sim/vehicle/simulated_vehicle.hpp"

using hal::sim::AttitudeTargets;
using hal::sim::SimulatedVehicle;
using hal::sim::SimVehicleConfig;
using hal::sim::Surface;

namespace {
constexpr hal::TimeNs kMs = hal::kNsPerMs;

SimVehicleConfig quiet() {
  SimVehicleConfig c;
  c.disturbance.position_sigma = c.disturbance.velocity_sigma = 0;
  c.disturbance.attitude_sigma = c.disturbance.height_sigma = 0;
  return c;
}

// Holds a command, re-sent every 5 ms as the control loop would, for `seconds`.
void hold_command(SimulatedVehicle& v, AttitudeTargets c, double seconds) {
  const hal::TimeNs end = v.truth().t + hal::from_seconds(seconds);
  while (v.truth().t < end) {
    v.command(c, v.truth().t);
    v.advance_to(v.truth().t + 5 * kMs);
  }
}

// The ARM7's motor start, as from the RC: minimum thrust, yaw full negative,
// held; then neutral.
AttitudeTargets sticks(double yaw) {
  AttitudeTargets c;
  c.thrust_enabled = c.yaw_enabled = true;
  c.yaw_stick = yaw;
  return c;
}
void start_motors(SimulatedVehicle& v) {
  hold_command(v, sticks(-1.0), 0.5);
  hold_command(v, sticks(0.0), 0.1);
}

AttitudeTargets thrust_only(double fraction) {
  AttitudeTargets c;
  c.thrust = fraction;
  c.thrust_enabled = c.yaw_enabled = true;
  return c;
}
}  // namespace

TEST_CASE("sim vehicle: sits on the floor below hover thrust and lifts off above it") {
  SimulatedVehicle v(quiet(), 1);
  v.place_on_floor(5, 5, 0);
  start_motors(v);
  const double hover = v.hover_fraction();
  CHECK(hover == Approx(1.2 * 9.81 / 24.0).epsilon(0.15));  // about half of full thrust
  hold_command(v, thrust_only(hover * 0.9), 2.0);
  CHECK(v.truth().on_ground);
  CHECK(v.truth().position.z() == 0.0);
  hold_command(v, thrust_only(hover * 1.15), 2.0);
  CHECK_FALSE(v.truth().on_ground);
  CHECK(v.truth().position.z() > 0.5);
  CHECK(v.collision_count() == 0);
}

TEST_CASE("sim vehicle: roll follows the command with lag") {
  SimulatedVehicle v(quiet(), 1);
  v.place_on_floor(10, 7, 0);
  start_motors(v);
  hold_command(v, thrust_only(v.hover_fraction() * 1.2), 1.0);  // airborne
  AttitudeTargets c = thrust_only(v.hover_fraction());
  c.roll = -0.0998;
  v.command(c, v.truth().t);
  v.advance_to(v.truth().t + 20 * kMs);
  const double early = v.truth().roll;
  hold_command(v, c, 1.0);
  const double settled = v.truth().roll;
  CHECK(settled == Approx(-0.0998).epsilon(0.01));
  // Lag: after 20 ms it has covered only a part of the way.
  CHECK(std::abs(early) < 0.5 * std::abs(settled));
  CHECK(std::abs(early) > 0.0);
  // Negative roll tilts the thrust toward +y (body z = (.., -sin r, ..)).
  CHECK(v.truth().velocity.y() > 0.1);
}

TEST_CASE("sim vehicle: attitude rate is limited (a full-stick step takes its time)") {
  SimulatedVehicle v(quiet(), 1);
  start_motors(v);
  hold_command(v, thrust_only(v.hover_fraction() * 1.3), 1.0);
  AttitudeTargets c = thrust_only(v.hover_fraction() * 1.3);
  c.pitch = 0.89;
  v.command(c, v.truth().t);
  v.advance_to(v.truth().t + 100 * kMs);
  CHECK(v.truth().pitch <= v.config().autopilot.max_attitude_rate * 0.1 + 1e-9);
  CHECK(v.truth().pitch_rate == Approx(v.config().autopilot.max_attitude_rate));
}

TEST_CASE("sim vehicle: yaw rate follows with a first-order lag") {
  SimulatedVehicle v(quiet(), 1);
  start_motors(v);
  hold_command(v, thrust_only(v.hover_fraction() * 1.2), 1.0);
  AttitudeTargets c = thrust_only(v.hover_fraction());
  c.yaw_rate = 1.0;
  hold_command(v, c, v.config().autopilot.yaw_rate_tau);
  CHECK(v.truth().yaw_rate == Approx((1 - std::exp(-1.0)) * 1.0).epsilon(0.05));
  hold_command(v, c, 1.0);
  CHECK(v.truth().yaw_rate == Approx(1.0).epsilon(0.01));
}

TEST_CASE("sim vehicle: hitting a wall is detected once per contact and the vehicle stays inside") {
  SimulatedVehicle v(quiet(), 1);
  v.place_on_floor(18.5, 7, 0);
  start_motors(v);
  hold_command(v, thrust_only(v.hover_fraction() * 1.2), 1.0);
  AttitudeTargets c = thrust_only(v.hover_fraction() * 1.02);
  c.pitch = 0.13;  // nose down: accelerate +x toward the x-max wall
  hold_command(v, c, 4.0);
  REQUIRE(v.collision_count() == 1);
  CHECK(v.collision(0).surface == Surface::wall_x_max);
  CHECK(v.collision(0).speed > 0.1);
  CHECK(v.wall_collision_count() == 1);
  CHECK(v.truth().position.x() <= 20 - v.config().airframe.radius + 1e-9);
}

TEST_CASE("sim vehicle: a soft landing is ground contact, a drop is a floor collision") {
  SimulatedVehicle v(quiet(), 1);
  start_motors(v);
  hold_command(v, thrust_only(v.hover_fraction() * 1.2), 1.5);
  REQUIRE(v.truth().position.z() > 0.3);
  hold_command(v, thrust_only(v.hover_fraction() * 0.97), 15.0);  // gentle sink
  CHECK(v.truth().on_ground);
  CHECK(v.collision_count() == 0);
  CHECK(v.max_floor_impact_speed() < 1.0);
  hold_command(v, thrust_only(v.hover_fraction() * 1.3), 2.0);  // up again
  REQUIRE(v.truth().position.z() > 2.0);
  hold_command(v, thrust_only(0.05), 3.0);  // cut: a drop
  REQUIRE(v.collision_count() == 1);
  CHECK(v.collision(0).surface == Surface::floor);
  CHECK(v.collision(0).speed > 1.0);
  CHECK(v.wall_collision_count() == 0);
}

TEST_CASE("sim vehicle: without commands the autopilot levels, descends at its fixed rate and stops on the floor") {
  SimulatedVehicle v(quiet(), 1);
  start_motors(v);
  hold_command(v, thrust_only(v.hover_fraction() * 1.2), 2.5);
  REQUIRE(v.truth().position.z() > 1.5);
  // Silence: no more command() calls.
  v.advance_to(v.truth().t + hal::from_seconds(3.0));
  CHECK(v.truth().emergency);
  CHECK(v.truth().velocity.z() == Approx(-v.config().autopilot.emergency_descent_rate).margin(0.1));
  v.advance_to(v.truth().t + hal::from_seconds(20.0));
  CHECK(v.truth().on_ground);
  CHECK_FALSE(v.truth().motors_on);
  CHECK(v.collision_count() == 0);
}

TEST_CASE("sim vehicle: drag makes a level vehicle drift with the mean wind") {
  SimVehicleConfig cfg = quiet();
  cfg.disturbance.mean_wind = Eigen::Vector3d(1.5, 0, 0);
  SimulatedVehicle v(cfg, 1);
  v.place_on_floor(1, 7, 0);
  start_motors(v);
  hold_command(v, thrust_only(v.hover_fraction() * 1.1), 1.0);
  hold_command(v, thrust_only(v.hover_fraction() * 1.01), 12.0);  // slightly up: never touches the floor
  REQUIRE_FALSE(v.truth().on_ground);
  REQUIRE(v.collision_count() == 0);
  CHECK(v.truth().velocity.x() == Approx(1.5).epsilon(0.05));  // tau = m / drag = 3.4 s
}

TEST_CASE("sim vehicle: the battery sags under load and its charge lowers the available thrust") {
  SimVehicleConfig cfg = quiet();
  cfg.battery.capacity_ah = 0.2;  // a small pack, to see the discharge in seconds
  SimulatedVehicle v(cfg, 1);
  start_motors(v);
  hold_command(v, thrust_only(0), 0.1);
  const double v_rest = v.battery_voltage();
  const double hover_full = v.hover_fraction();
  hold_command(v, thrust_only(hover_full * 1.05), 0.5);
  const double v_loaded = v.battery_voltage();
  CHECK(v_loaded < v_rest - 0.2);  // I R sag
  hold_command(v, thrust_only(v.hover_fraction()), 30.0);
  CHECK(v.state_of_charge() < 0.6);
  CHECK(v.hover_fraction() > hover_full * 1.05);
}

TEST_CASE("sim vehicle: deterministic for a seed, different for another") {
  SimVehicleConfig cfg;
  cfg.disturbance.turbulence_sigma = 0.5;
  auto run = [&](std::uint64_t seed) {
    SimulatedVehicle v(cfg, seed);
    start_motors(v);
    hold_command(v, thrust_only(v.hover_fraction() * 1.1), 3.0);
    const auto m = v.measure();
    return Eigen::Vector3d(v.truth().position + m.position);
  };
  const Eigen::Vector3d a = run(42), b = run(42), c = run(43);
  CHECK(a == b);
  CHECK((a - c).norm() > 1e-6);
}

TEST_CASE("sim vehicle: measurement noise has the configured spread") {
  SimVehicleConfig cfg;
  cfg.disturbance.position_sigma = 0.05;
  SimulatedVehicle v(cfg, 9);
  start_motors(v);
  double sum = 0, sum_sq = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double e = v.measure().position.x() - v.truth().position.x();
    sum += e;
    sum_sq += e * e;
  }
  const double mean = sum / n;
  CHECK(std::abs(mean) < 0.002);
  CHECK(std::sqrt(sum_sq / n - mean * mean) == Approx(0.05).epsilon(0.03));
}

TEST_CASE("sim vehicle: thrust alone does not start the motors, the start stick held for motor_stick_s does") {
  SimulatedVehicle v(quiet(), 1);
  v.place_on_floor(5, 5, 0);
  hold_command(v, thrust_only(0.8), 1.0);
  CHECK_FALSE(v.truth().motors_on);
  CHECK(v.truth().on_ground);
  const AttitudeTargets start = sticks(-1.0);
  hold_command(v, start, v.config().autopilot.motor_stick_s * 0.6);
  CHECK_FALSE(v.truth().motors_on);  // not held long enough
  hold_command(v, start, v.config().autopilot.motor_stick_s * 0.6);
  CHECK(v.truth().motors_on);
  // Running at minimum thrust: idle, still on the floor.
  hold_command(v, sticks(0.0), 0.5);
  CHECK(v.truth().motors_on);
  CHECK(v.truth().on_ground);
  CHECK(v.truth().thrust > 0);
}

TEST_CASE("sim vehicle: the stop stick stops the motors, but only after the yaw stick came back to neutral") {
  SimulatedVehicle v(quiet(), 1);
  v.place_on_floor(5, 5, 0);
  hold_command(v, sticks(-1.0), 0.5);
  REQUIRE(v.truth().motors_on);
  hold_command(v, sticks(1.0), 1.0);  // straight from full negative to full positive: not a toggle
  CHECK(v.truth().motors_on);
  hold_command(v, sticks(0.0), 0.1);
  hold_command(v, sticks(1.0), 0.5);
  CHECK_FALSE(v.truth().motors_on);
}

TEST_CASE("sim vehicle: with the pilot's switch off serial commands are ignored and the pilot holds the height") {
  SimulatedVehicle v(quiet(), 1);
  v.place_on_floor(5, 5, 0);
  start_motors(v);
  hold_command(v, thrust_only(v.hover_fraction() * 1.2), 1.5);
  REQUIRE_FALSE(v.truth().on_ground);
  hold_command(v, thrust_only(v.hover_fraction()), 1.0);
  v.set_serial_enabled(false, v.truth().t);
  const double z = v.truth().position.z();
  // Full thrust and roll on the wire: ignored.
  AttitudeTargets wild = thrust_only(1.0);
  wild.roll = 0.8;
  hold_command(v, wild, 3.0);
  CHECK(v.truth().position.z() == Approx(z).margin(0.3));
  CHECK(std::abs(v.truth().roll) < 0.01);
  CHECK_FALSE(v.truth().emergency);
  // Back on after a silence longer than the command timeout: no emergency descent.
  v.set_serial_enabled(true, v.truth().t);
  hold_command(v, thrust_only(v.hover_fraction()), 1.0);
  CHECK_FALSE(v.truth().emergency);
  CHECK(v.truth().motors_on);
}
