#include "hal/sim/vehicle/simulated_vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "hal/kit/angles.hpp"

namespace hal::sim {

namespace {
constexpr double kG = 9.81;

// R = Rz(yaw) Ry(pitch) Rx(roll) applied to the body z axis.
Eigen::Vector3d body_z(double roll, double pitch, double yaw) {
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  const double sy = std::sin(yaw), cy = std::cos(yaw);
  const Eigen::Vector3d z_yaw_frame(sp * cr, -sr, cp * cr);
  return {cy * z_yaw_frame.x() - sy * z_yaw_frame.y(), sy * z_yaw_frame.x() + cy * z_yaw_frame.y(), z_yaw_frame.z()};
}
}  // namespace

const char* to_string(Surface s) {
  switch (s) {
    case Surface::floor: return "floor";
    case Surface::ceiling: return "ceiling";
    case Surface::wall_x_min: return "wall-x-min";
    case Surface::wall_x_max: return "wall-x-max";
    case Surface::wall_y_min: return "wall-y-min";
    case Surface::wall_y_max: return "wall-y-max";
  }
  return "?";
}

SimulatedVehicle::SimulatedVehicle(const SimVehicleConfig& cfg, std::uint64_t seed, TimeNs start)
    : cfg_(cfg), start_(start), soc_(cfg.battery.initial_charge), rng_(seed) {
  s_.t = start;
  v_loaded_ = cfg_.battery.v_empty + (cfg_.battery.v_full - cfg_.battery.v_empty) * soc_;
  place_on_floor(0.5 * (cfg_.hold.min.x() + cfg_.hold.max.x()), 0.5 * (cfg_.hold.min.y() + cfg_.hold.max.y()), 0);
}

void SimulatedVehicle::place_on_floor(double x, double y, double yaw) {
  const TimeNs t = s_.t;
  s_ = TruthState{};
  s_.t = t;
  s_.position = Eigen::Vector3d(x, y, cfg_.hold.min.z());
  s_.yaw = yaw;
  s_.on_ground = true;
}

void SimulatedVehicle::command(const AttitudeTargets& c, TimeNs t) {
  if (!serial_enabled_) return;  // the ARM7 obeys the RC only
  cmd_ = c;
  last_cmd_t_ = t;
  ever_commanded_ = true;
}

void SimulatedVehicle::set_serial_enabled(bool on, TimeNs t) {
  if (on == serial_enabled_) return;
  serial_enabled_ = on;
  // Switched back: the link's silence while the pilot flew is no timeout.
  if (on) last_cmd_t_ = t;
  cmd_ = AttitudeTargets{};
  motor_stick_held_s_ = 0;
}

double SimulatedVehicle::hover_fraction() const {
  const double scale = (v_loaded_ / cfg_.battery.v_nominal) * (v_loaded_ / cfg_.battery.v_nominal);
  return cfg_.airframe.mass * kG / (cfg_.airframe.max_thrust * scale);
}

Eigen::Vector3d SimulatedVehicle::wind_at(double t_s, double dt) {
  const DisturbanceParams& d = cfg_.disturbance;
  Eigen::Vector3d w = d.mean_wind;
  for (int i = 0; i < d.gust_count && i < DisturbanceParams::kMaxGusts; ++i) {
    const WindGust& g = d.gusts[static_cast<std::size_t>(i)];
    if (t_s >= g.start_s && t_s < g.start_s + g.duration_s) w += g.wind;
  }
  if (d.turbulence_sigma > 0) {
    // Ornstein-Uhlenbeck: stationary standard deviation sigma, correlation time tau.
    const double a = dt / d.turbulence_tau;
    const double b = std::sqrt(2.0 * a);
    turbulence_.x() += -a * turbulence_.x() + b * d.turbulence_sigma * gaussian();
    turbulence_.y() += -a * turbulence_.y() + b * d.turbulence_sigma * gaussian();
    turbulence_.z() += -a * turbulence_.z() + b * (d.turbulence_sigma / 3) * gaussian();
    w += turbulence_;
  }
  return w;
}

void SimulatedVehicle::record(Surface s, double speed) {
  const auto bit = static_cast<std::uint8_t>(1u << static_cast<unsigned>(s));
  const bool new_contact = (in_contact_ & bit) == 0;
  in_contact_ |= bit;
  if (!new_contact) return;
  if (collision_count_ < kMaxCollisions) {
    Collision& c = collisions_[static_cast<std::size_t>(collision_count_)];
    c.t = s_.t;
    c.surface = s;
    c.speed = speed;
    c.position = s_.position;
  }
  ++collision_count_;
}

int SimulatedVehicle::wall_collision_count() const {
  int n = 0;
  for (int i = 0; i < std::min(collision_count_, kMaxCollisions); ++i) {
    if (collisions_[static_cast<std::size_t>(i)].surface != Surface::floor) ++n;
  }
  return n;
}

void SimulatedVehicle::substep(double dt) {
  const AirframeParams& af = cfg_.airframe;
  const AutopilotParams& ap = cfg_.autopilot;
  const double t_s = to_seconds(s_.t - start_);

  // --- the ARM7: targets from the command, or its own emergency descent ---
  double roll_target = 0, pitch_target = 0, yaw_rate_target = 0, thrust_target = 0;
  const bool timed_out =
      serial_enabled_ && ever_commanded_ && to_seconds(s_.t - last_cmd_t_) > ap.command_timeout_s;
  if (timed_out && s_.motors_on) s_.emergency = true;
  const double v_scale = (v_loaded_ / cfg_.battery.v_nominal) * (v_loaded_ / cfg_.battery.v_nominal);
  const double thrust_max = af.max_thrust * v_scale;
  if (s_.emergency) {
    // Level, descend at a fixed rate on its own (barometric) climb rate, motors off on the floor.
    const double a = 4.0 * (-ap.emergency_descent_rate - s_.velocity.z());
    thrust_target = std::clamp(af.mass * (kG + a), 0.0, thrust_max);
    if (s_.on_ground) {
      emergency_ground_s_ += dt;
      if (emergency_ground_s_ > 1.0) s_.motors_on = false;
    }
    if (!s_.motors_on) thrust_target = 0;
  } else if (!serial_enabled_) {
    // The safety pilot: level, hold the height.
    const double a = 4.0 * (0.0 - s_.velocity.z());
    thrust_target = s_.motors_on ? std::clamp(af.mass * (kG + a), 0.0, thrust_max) : 0;
  } else {
    roll_target = cmd_.roll;
    pitch_target = cmd_.pitch;
    yaw_rate_target = cmd_.yaw_rate;
    // Motor start and stop: the sticks, held, with neutral between two toggles.
    const bool sticks = cmd_.thrust_enabled && cmd_.yaw_enabled && cmd_.thrust <= ap.motor_stick_thrust;
    const bool toggle =
        sticks && (s_.motors_on ? cmd_.yaw_stick >= ap.motor_stick_yaw : cmd_.yaw_stick <= -ap.motor_stick_yaw);
    if (std::abs(cmd_.yaw_stick) < ap.motor_stick_yaw / 2) stick_was_neutral_ = true;
    if (toggle && stick_was_neutral_) {
      motor_stick_held_s_ += dt;
      if (motor_stick_held_s_ >= ap.motor_stick_s) {
        s_.motors_on = !s_.motors_on;
        motor_stick_held_s_ = 0;
        stick_was_neutral_ = false;
      }
    } else {
      motor_stick_held_s_ = 0;
    }
    const double frac = std::clamp(cmd_.thrust, 0.0, 1.0);
    thrust_target = s_.motors_on ? std::max(cmd_.thrust_enabled ? frac : 0.0, ap.idle_thrust_fraction) * thrust_max : 0;
  }
  s_.thrust += (thrust_target - s_.thrust) * std::min(1.0, dt / af.motor_tau);

  // --- attitude: second-order tracking with a rate limit ---
  const double w2 = ap.attitude_omega * ap.attitude_omega, c = 2 * ap.attitude_zeta * ap.attitude_omega;
  auto track = [&](double& angle, double& rate, double target) {
    rate += (w2 * (target - angle) - c * rate) * dt;
    rate = std::clamp(rate, -ap.max_attitude_rate, ap.max_attitude_rate);
    angle += rate * dt;
  };
  track(s_.roll, s_.roll_rate, roll_target);
  track(s_.pitch, s_.pitch_rate, pitch_target);
  s_.yaw_rate += (yaw_rate_target - s_.yaw_rate) * std::min(1.0, dt / ap.yaw_rate_tau);

  // --- forces ---
  s_.wind = wind_at(t_s, dt);
  const Eigen::Vector3d rel = s_.wind - s_.velocity;
  Eigen::Vector3d f = body_z(s_.roll, s_.pitch, s_.yaw) * s_.thrust;
  f.z() -= af.mass * kG;
  f.x() += af.drag_xy * rel.x();
  f.y() += af.drag_xy * rel.y();
  f.z() += af.drag_z * rel.z();

  const HoldParams& h = cfg_.hold;
  if (s_.on_ground) {
    // Sitting: the floor carries the weight; leaves when thrust exceeds it.
    if (f.z() <= 0) {
      s_.velocity.setZero();
      s_.roll = s_.pitch = s_.roll_rate = s_.pitch_rate = 0;
      s_.yaw_rate = 0;
      s_.position.z() = h.min.z();
    } else {
      s_.on_ground = false;
    }
  }
  if (!s_.on_ground) {
    const Eigen::Vector3d a = f / af.mass;
    s_.velocity += a * dt;
    s_.position += s_.velocity * dt;
    s_.yaw = kit::wrap_angle(s_.yaw + s_.yaw_rate * dt);
  }

  // --- the hold ---
  std::uint8_t touching = 0;
  auto contact = [&](Surface s) { touching |= static_cast<std::uint8_t>(1u << static_cast<unsigned>(s)); };
  if (s_.position.z() < h.min.z()) {
    const double impact = -s_.velocity.z();
    max_floor_impact_ = std::max(max_floor_impact_, impact);
    if (impact > h.hard_landing_speed) {
      record(Surface::floor, impact);
      contact(Surface::floor);
    }
    s_.position.z() = h.min.z();
    s_.velocity.setZero();
    s_.on_ground = true;
  }
  const double r = af.radius;
  auto wall = [&](int axis, double lo, double hi, Surface s_lo, Surface s_hi) {
    double& p = s_.position[axis];
    double& v = s_.velocity[axis];
    if (p < lo + r) {
      record(s_lo, std::abs(v));
      contact(s_lo);
      p = lo + r;
      v = std::max(0.0, v);
    } else if (p > hi - r) {
      record(s_hi, std::abs(v));
      contact(s_hi);
      p = hi - r;
      v = std::min(0.0, v);
    }
  };
  wall(0, h.min.x(), h.max.x(), Surface::wall_x_min, Surface::wall_x_max);
  wall(1, h.min.y(), h.max.y(), Surface::wall_y_min, Surface::wall_y_max);
  if (s_.position.z() > h.max.z() - 0.1) {
    record(Surface::ceiling, std::abs(s_.velocity.z()));
    contact(Surface::ceiling);
    s_.position.z() = h.max.z() - 0.1;
    s_.velocity.z() = std::min(0.0, s_.velocity.z());
  }
  in_contact_ &= touching;  // a contact ends when the vehicle leaves the surface

  // --- battery ---
  const BatteryParams& b = cfg_.battery;
  const double hover_thrust = af.mass * kG;
  const double load = s_.thrust / hover_thrust;
  current_ = b.avionics_current + b.hover_current * load * std::sqrt(std::max(load, 0.0));
  soc_ = std::max(0.0, soc_ - current_ * dt / (3600.0 * b.capacity_ah));
  v_loaded_ = b.v_empty + (b.v_full - b.v_empty) * soc_ - current_ * b.internal_resistance;
}

void SimulatedVehicle::advance_to(TimeNs t) {
  const TimeNs step = cfg_.substep;
  while (s_.t + step <= t) {
    substep(to_seconds(step));
    s_.t += step;
  }
  if (t > s_.t) {
    substep(to_seconds(t - s_.t));
    s_.t = t;
  }
}

Measurement SimulatedVehicle::measure() {
  const DisturbanceParams& d = cfg_.disturbance;
  Measurement m;
  m.t = s_.t;
  for (int i = 0; i < 3; ++i) {
    m.position[i] = s_.position[i] + d.position_sigma * gaussian();
    m.velocity[i] = s_.velocity[i] + d.velocity_sigma * gaussian();
  }
  m.roll = s_.roll + d.attitude_sigma * gaussian();
  m.pitch = s_.pitch + d.attitude_sigma * gaussian();
  m.yaw = kit::wrap_angle(s_.yaw + d.attitude_sigma * gaussian());
  m.height = std::max(0.0, s_.position.z() - cfg_.hold.min.z() + d.height_sigma * gaussian());
  m.battery_voltage = v_loaded_;
  return m;
}

}  // namespace hal::sim
