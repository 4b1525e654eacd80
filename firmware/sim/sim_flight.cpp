#include "firmware/sim/sim_flight.hpp"

#include <algorithm>
#include <cmath>

#include "hal/rate_executive.hpp"
#include "hal/virtual_clock.hpp"

namespace firmware::sim {

SimFlightConfig default_config() {
  SimFlightConfig c;
  c.executive.failsafe.fence.min = c.vehicle.hold.min;
  c.executive.failsafe.fence.max = c.vehicle.hold.max;
  return c;
}

namespace {
bool active(const SimFlightConfig& cfg, Fault::Kind k, double t_s) {
  for (const Fault& f : cfg.faults) {
    if (f.kind == k && t_s >= f.at_s) return true;
  }
  return false;
}
}  // namespace

FlightResult fly(const control::Mission& mission, const SimFlightConfig& cfg) {
  FlightResult result;
  hal::VirtualClock clock(0);
  hal::sim::SimulatedVehicle vehicle(cfg.vehicle, cfg.seed, 0);
  vehicle.place_on_floor(cfg.start_x, cfg.start_y, cfg.start_yaw);
  control::MissionExecutive exec(cfg.executive);

  // Half a second on the floor, so that every sensor has reported.
  const hal::TimeNs t0 = hal::from_seconds(0.5);
  vehicle.advance_to(t0);
  clock.advance_to(t0);

  control::VehicleEstimate est;
  control::HealthInputs health;
  Eigen::Vector3d estimate_offset = Eigen::Vector3d::Zero();
  std::vector<bool> jump_done(cfg.faults.size(), false);

  auto make_estimate = [&](hal::TimeNs now) {
    const double t_s = hal::to_seconds(now - t0);
    const hal::sim::Measurement m = vehicle.measure();
    for (std::size_t i = 0; i < cfg.faults.size(); ++i) {
      const Fault& f = cfg.faults[i];
      if (f.kind == Fault::Kind::EstimatorJump && !jump_done[i] && t_s >= f.at_s) {
        jump_done[i] = true;
        estimate_offset += f.jump;
        ++est.reset_count;
        est.reset_delta = f.jump;
      }
      if (f.kind == Fault::Kind::BatteryDrain && !jump_done[i] && t_s >= f.at_s) {
        jump_done[i] = true;
        vehicle.set_state_of_charge(f.value);
      }
    }
    est.stamp = m.t;
    est.position = m.position + estimate_offset;
    est.velocity = m.velocity;
    est.roll = m.roll;
    est.pitch = m.pitch;
    est.yaw = m.yaw;
    est.position_valid = !active(cfg, Fault::Kind::PositionLost, t_s);
    est.position_sigma = 0.03;
    for (const Fault& f : cfg.faults) {
      if (f.kind == Fault::Kind::PositionDegraded && t_s >= f.at_s) est.position_sigma = f.value;
    }
    est.height = m.height;
    est.height_valid = !active(cfg, Fault::Kind::HeightLost, t_s);
    if (est.height_valid) health.last_height_ns = m.t;
    if (!active(cfg, Fault::Kind::AutopilotLinkLost, t_s)) health.last_autopilot_ns = m.t;
    if (!active(cfg, Fault::Kind::BaseLinkLost, t_s)) health.last_base_ns = m.t;
    health.battery_voltage = m.battery_voltage;
  };

  make_estimate(t0);
  result.start_ns = t0;
  result.start_error = exec.start(mission, t0, est, health);
  if (!result.start_error.empty()) return result;

  result.waypoint_error_max.assign(mission.waypoints.size(), -1.0);
  const std::size_t expected_samples =
      static_cast<std::size_t>(cfg.max_duration_s * cfg.rate_hz / std::max(1, cfg.record_every)) + 16;
  result.samples.reserve(expected_samples);
  result.events.reserve(512);

  hal::RateExecutive loop("control", clock, hal::period_from_hz(cfg.rate_hz));
  double err_sq_sum = 0;
  std::uint64_t err_n = 0;
  double last_roll = 0, last_pitch = 0;
  bool have_last = false;
  double disarmed_for = 0;
  const hal::TimeNs t_end = t0 + hal::from_seconds(cfg.max_duration_s);

  loop.add_step("sim-control", [&](const hal::Tick& tick) {
    const hal::TimeNs now = tick.now;
    vehicle.advance_to(now);
    make_estimate(now);
    const control::ExecutiveOutput& out = exec.step(now, est, health);
    const double t_s = hal::to_seconds(now - t0);
    if (!active(cfg, Fault::Kind::AutopilotLinkLost, t_s)) {
      const control::CtrlInputValues w = control::to_ctrl_input(out.setpoint);
      vehicle.command(hal::sim::CtrlInput{w.pitch, w.roll, w.yaw, w.thrust, w.ctrl}, now);
    }
    const hal::sim::TruthState& truth = vehicle.truth();

    control::MissionEvent e;
    while (exec.pop_event(e)) result.events.push_back(e);

    // Tracking and per-waypoint errors against the truth.
    if (out.phase == control::FlightPhase::ToWaypoint || out.phase == control::FlightPhase::AtWaypoint) {
      const double err = (truth.position - (out.reference.position - estimate_offset)).norm();
      err_sq_sum += err * err;
      ++err_n;
      result.tracking_max = std::max(result.tracking_max, err);
    }
    if (out.phase == control::FlightPhase::AtWaypoint && exec.waypoint_index() >= 0) {
      const auto i = static_cast<std::size_t>(exec.waypoint_index());
      const control::Waypoint& w = mission.waypoints[i];
      const double d = (truth.position - Eigen::Vector3d(w.x, w.y, w.z)).norm();
      result.waypoint_error_max[i] = std::max(result.waypoint_error_max[i], d);
    }
    if (out.setpoint.motors_on && exec.airborne()) {
      if (have_last) {
        result.max_attitude_command_step =
            std::max({result.max_attitude_command_step, std::abs(out.setpoint.roll - last_roll),
                      std::abs(out.setpoint.pitch - last_pitch)});
      }
      last_roll = out.setpoint.roll;
      last_pitch = out.setpoint.pitch;
      have_last = true;
    } else {
      have_last = false;
    }

    if (cfg.record_every > 0 && tick.cycle % static_cast<std::uint64_t>(cfg.record_every) == 0) {
      FlightSample s;
      s.t = t_s;
      s.truth = truth.position;
      s.estimate = est.position;
      s.reference = out.reference.position;
      s.roll = truth.roll;
      s.pitch = truth.pitch;
      s.yaw = truth.yaw;
      s.cmd_roll = out.setpoint.roll;
      s.cmd_pitch = out.setpoint.pitch;
      s.cmd_thrust = out.setpoint.thrust;
      s.battery_voltage = vehicle.battery_voltage();
      s.phase = out.phase;
      if (result.samples.size() < result.samples.capacity()) result.samples.push_back(s);
    }

    if (out.phase == control::FlightPhase::Disarmed) {
      disarmed_for += hal::to_seconds(loop.period());
    }
    // Done: disarmed and the vehicle has come to rest (1.5 s lets the ARM7's
    // own emergency landing finish too), or out of time.
    const bool at_rest = truth.on_ground && !truth.motors_on;
    if ((out.phase == control::FlightPhase::Disarmed && disarmed_for > 1.5 && at_rest) ||
        (out.phase == control::FlightPhase::Disarmed && disarmed_for > 60) || now >= t_end) {
      loop.request_stop();
    }
  });
  loop.run();

  const hal::sim::TruthState& truth = vehicle.truth();
  result.control_cycles = loop.timing().cycles;
  result.duration_s = hal::to_seconds(clock.now() - t0);
  result.final_phase = exec.phase();
  result.reached_end = exec.phase() == control::FlightPhase::Disarmed;
  result.landed = truth.on_ground && !truth.motors_on;
  result.wall_collisions = vehicle.wall_collision_count();
  result.collisions = vehicle.collision_count();
  result.max_floor_impact = vehicle.max_floor_impact_speed();
  for (int i = 0; i < std::min(vehicle.collision_count(), hal::sim::SimulatedVehicle::kMaxCollisions); ++i) {
    result.collision_list.push_back(vehicle.collision(i));
  }
  result.latched = exec.latched_failsafe();
  result.latched_reasons = exec.latched_reasons();
  result.tracking_rms = err_n ? std::sqrt(err_sq_sum / static_cast<double>(err_n)) : 0;
  result.captures = exec.captures_requested();
  return result;
}

}  // namespace firmware::sim
