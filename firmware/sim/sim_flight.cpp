#include "firmware/sim/sim_flight.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "estimation/loop/estimation_loop.hpp"
#include "firmware/attitude_command.hpp"
#include "firmware/sim/sim_description.hpp"
#include "estimation/loop/laser_odometry_worker.hpp"
#include "hal/rate_executive.hpp"
#include "hal/triple_buffer.hpp"
#include "hal/virtual_clock.hpp"

namespace firmware::sim {

namespace ef = estimation::fusion;
namespace el = estimation::loop;

const char* to_string(Estimator e) {
  switch (e) {
    case Estimator::truth_plus_noise: return "truth_plus_noise";
    case Estimator::fusion: return "fusion";
  }
  return "?";
}

SimFlightConfig default_config() {
  SimFlightConfig c;
  const firmware::VehicleDescription& v = firmware::builtin_vehicle();
  c.command_scale = v.autopilot.scale;
  apply_battery(v, c.vehicle.battery);
  firmware::apply_vehicle(v, c.executive);  // the flight section and the battery thresholds, as the image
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

// The planned flight between take-off and landing, every 0.25 m (the floor
// plates of the laser's hold go under it, never under the take-off or the
// touchdown point: the vehicle would stand on them).
std::vector<Eigen::Vector3d> planned_path(const control::Mission& mission, const SimFlightConfig& cfg) {
  std::vector<Eigen::Vector3d> corners{{cfg.start_x, cfg.start_y, mission.takeoff_height}};
  for (const control::Waypoint& w : mission.waypoints) corners.emplace_back(w.x, w.y, w.z);
  std::vector<Eigen::Vector3d> path;
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const Eigen::Vector3d d = corners[i + 1] - corners[i];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / 0.25)));
    for (int k = 0; k < n; ++k) path.push_back(corners[i] + d * (static_cast<double>(k) / n));
  }
  path.push_back(corners.back());
  const Eigen::Vector2d start(cfg.start_x, cfg.start_y), end = corners.back().head<2>();
  std::erase_if(path, [&](const Eigen::Vector3d& p) {
    return (p.head<2>() - start).norm() < 1.0 || (p.head<2>() - end).norm() < 1.0;
  });
  return path;
}

// The estimation loop and what feeds it: the simulated sensors, the drivers'
// rings, the latest-value buffer the controller reads.
struct FusionWorld {
  SensorRings rings;
  hal::TripleBuffer<msg::VehicleEstimate> control{msg::VehicleEstimate{}};
  hal::TripleBuffer<ef::FusedEstimate> telemetry{ef::FusedEstimate{}};
  SimulatedSensors sensors;
  ef::FusionConfig fusion_config;
  // The laser worker's rings, and the worker, run after each loop cycle
  // (on the vehicle it has its own thread).
  hal::SpscRing<ef::OdometryInput> laser{16};
  hal::SpscRing<ef::HeightInput> mirror{16};
  el::LaserOdometryWorker laser_worker;
  el::EstimationLoop loop;
  hal::TimeNs period;
  hal::TimeNs next_step = 0;
  std::uint64_t cycle = 0;

  FusionWorld(const SimFlightConfig& cfg, const std::vector<Eigen::Vector3d>& path)
      : sensors(cfg.sensors, cfg.vehicle.hold, path, cfg.seed),
        fusion_config(cfg.fusion ? *cfg.fusion : fusion_config_for(cfg.sensors)),
        laser_worker(fusion_config, rings.scans, laser, mirror),
        loop(fusion_config,
             el::LoopSources{&rings.attitude, &rings.imu, &rings.baro, &laser, nullptr, nullptr, &rings.tracker, &mirror},
             outputs()),
        period(hal::period_from_hz(cfg.estimation_rate_hz)) {}

  el::LoopOutputs outputs() {
    el::LoopOutputs o{&control, &telemetry, nullptr};
    o.laser_attitude = &laser_worker.attitude_in();
    return o;
  }

  // The sensors up to now, and the loop's cycles due by now.
  void run_until(hal::sim::SimulatedVehicle& vehicle, hal::TimeNs now) {
    sensors.run_until(vehicle, now, rings);
    if (now >= next_step) {
      loop.step(hal::Tick{cycle++, next_step, now});
      laser_worker.process_ready();
      next_step += period;
      if (next_step <= now) next_step = now + period;  // behind: resynchronise, as the executive does
    }
  }
};
}  // namespace

FlightResult fly(const control::Mission& mission, const SimFlightConfig& cfg) {
  FlightResult result;
  result.estimator = cfg.estimator;
  const bool fused = cfg.estimator == Estimator::fusion;
  hal::VirtualClock clock(0);
  hal::sim::SimulatedVehicle vehicle(cfg.vehicle, cfg.seed, 0);
  vehicle.place_on_floor(cfg.start_x, cfg.start_y, cfg.start_yaw);
  control::MissionExecutive exec(cfg.executive);
  control::LowLevelCommander commander(cfg.commander);
  std::unique_ptr<FusionWorld> world;
  if (fused) world = std::make_unique<FusionWorld>(cfg, planned_path(mission, cfg));

  // Half a second on the floor, so that every sensor has reported; with the
  // fusion two seconds, so that every source has been fused (the fusion runs
  // 150 ms behind) and the estimate is valid before the preflight check. The
  // loop starts at the pose the mission starts from, as on the vehicle.
  const hal::TimeNs t0 = hal::from_seconds(fused ? 2.0 : 0.5);
  if (fused) {
    world->loop.initialise(0, Eigen::Vector3d(cfg.start_x, cfg.start_y, 0.0), cfg.start_yaw);
    const hal::TimeNs warm_period = hal::period_from_hz(cfg.rate_hz);
    for (hal::TimeNs t = 0; t < t0; t += warm_period) {
      world->run_until(vehicle, t);
      clock.advance_to(t);
    }
  }
  vehicle.advance_to(t0);
  clock.advance_to(t0);

  msg::VehicleEstimate est;
  control::HealthInputs health;
  Eigen::Vector3d estimate_offset = Eigen::Vector3d::Zero();
  std::vector<bool> jump_done(cfg.faults.size(), false);  // a one-off fault (jump, drain, resume) done
  std::uint32_t jumps = 0;
  std::uint32_t fused_resets = 0;

  auto make_estimate = [&](hal::TimeNs now) {
    const double t_s = hal::to_seconds(now - t0);
    bool jumped = false;
    for (std::size_t i = 0; i < cfg.faults.size(); ++i) {
      const Fault& f = cfg.faults[i];
      if (f.kind == Fault::Kind::estimator_jump && !jump_done[i] && t_s >= f.at_s) {
        jump_done[i] = true;
        estimate_offset += f.jump;
        ++jumps;
        jumped = true;
        est.reset_delta = f.jump;
      }
      if (f.kind == Fault::Kind::battery_drain && !jump_done[i] && t_s >= f.at_s) {
        jump_done[i] = true;
        vehicle.set_state_of_charge(f.value);
      }
    }
    if (fused) {
      world->sensors.set_laser_unplugged(active(cfg, Fault::Kind::laser_unplugged, t_s));
      world->sensors.set_tracker_lost(active(cfg, Fault::Kind::tracker_lost, t_s));
      world->run_until(vehicle, now);
      const msg::VehicleEstimate& e = world->control.read();
      const Eigen::Vector3d delta = jumped ? est.reset_delta : Eigen::Vector3d::Zero();
      est = e;
      est.position += estimate_offset;
      if (e.reset_count != fused_resets) {
        // The fusion re-anchored: the controller shifts its reference by the jump.
        fused_resets = e.reset_count;
        est.reset_delta = e.reset_delta + delta;
      } else {
        est.reset_delta = delta;
      }
      est.reset_count = e.reset_count + jumps;
      // The fusion judges the height: valid while the mirror beams are in use,
      // or the baro carries it from where they last put it.
      if (e.height_valid) health.last_height_ns = e.stamp;
      health.battery_voltage = vehicle.battery_voltage();
    } else {
      const hal::sim::Measurement m = vehicle.measure();
      est.stamp = m.t;
      est.position = m.position + estimate_offset;
      est.velocity = m.velocity;
      est.roll = m.roll;
      est.pitch = m.pitch;
      est.yaw = m.yaw;
      est.position_valid = true;
      est.position_sigma = 0.03;
      est.height = m.height;
      est.height_valid = true;
      est.reset_count = jumps;
      health.battery_voltage = m.battery_voltage;
    }
    if (active(cfg, Fault::Kind::position_lost, t_s)) est.position_valid = false;
    for (const Fault& f : cfg.faults) {
      if (f.kind == Fault::Kind::position_degraded && t_s >= f.at_s) est.position_sigma = f.value;
    }
    if (active(cfg, Fault::Kind::height_lost, t_s)) est.height_valid = false;
    if (!fused && est.height_valid) health.last_height_ns = now;
    if (!active(cfg, Fault::Kind::autopilot_link_lost, t_s)) health.last_autopilot_ns = now;
    if (!active(cfg, Fault::Kind::base_link_lost, t_s)) health.last_base_ns = now;
    // The safety pilot's switch, and the operator's resume after it came back.
    for (std::size_t i = 0; i < cfg.faults.size(); ++i) {
      const Fault& f = cfg.faults[i];
      if (f.kind != Fault::Kind::pilot_takeover || t_s < f.at_s) continue;
      const bool off = t_s < f.at_s + f.value;
      if (off != !vehicle.serial_enabled()) vehicle.set_serial_enabled(!off, now);
      if (!jump_done[i] && t_s >= f.at_s + f.value + cfg.resume_delay_s) {
        jump_done[i] = true;  // the operator's one "continue"
        exec.resume(now, est);
      }
    }
    health.serial_enabled = vehicle.serial_enabled();
    health.motors_running = vehicle.truth().motors_on;
  };

  make_estimate(t0);
  result.start_ns = t0;
  result.start = exec.start(mission, t0, est, health);
  if (!result.start.ok()) return result;

  result.waypoint_error_max.assign(mission.waypoints.size(), -1.0);
  const std::size_t expected_samples =
      static_cast<std::size_t>(cfg.max_duration_s * cfg.rate_hz / std::max(1, cfg.record_every)) + 16;
  result.samples.reserve(expected_samples);
  result.events.reserve(512);

  hal::RateExecutive loop("control", clock, hal::period_from_hz(cfg.rate_hz));
  double err_sq_sum = 0;
  std::uint64_t err_n = 0;
  double exy_sq = 0, ez_sq = 0;
  std::uint64_t e_n = 0, exy_n = 0, ez_n = 0;  // airborne cycles; those the estimate claimed x-y / z valid
  double last_roll = 0, last_pitch = 0;
  bool have_last = false;
  double disarmed_for = 0;
  const hal::TimeNs t_end = t0 + hal::from_seconds(cfg.max_duration_s);

  loop.add_step("sim-control", [&](const hal::Tick& tick) {
    const hal::TimeNs now = tick.now;
    if (!fused) vehicle.advance_to(now);  // the fusion's sensors advance it, sample by sample
    make_estimate(now);
    const control::ExecutiveOutput& out = exec.step(now, est, health);
    const double t_s = hal::to_seconds(now - t0);
    const bool link = !active(cfg, Fault::Kind::autopilot_link_lost, t_s);
    const control::AutopilotReport ll{link, vehicle.serial_enabled(), vehicle.truth().motors_on};
    const control::LowLevelCommand cmd = commander.step(now, out.setpoint, out.commanding, ll);
    if (link && cmd.kind != control::LowLevelCommand::Kind::none) {
      // On the wire as the link would send it, read back as the LL reads it.
      const drivers::asctec::CtrlInput w = firmware::ctrl_input(cmd, cfg.command_scale);
      vehicle.command(simulated_arm7_reads(w, cfg.command_scale), now);
    }
    const hal::sim::TruthState& truth = vehicle.truth();
    std::uint8_t sources = 0;
    if (fused) {
      const ef::FusedEstimate& fe = world->telemetry.read();
      for (int i = 0; i < ef::kSourceCount; ++i) {
        if (fe.sources[static_cast<std::size_t>(i)].active) sources |= source_bit(static_cast<ef::Source>(i));
      }
    }
    if (exec.airborne()) {
      const Eigen::Vector3d d = est.position - estimate_offset - truth.position;
      const double exy = d.head<2>().norm(), ez = std::abs(d.z());
      ++e_n;
      // Scored only where the estimate claimed to be valid: a position flagged
      // invalid is not used by the controller, its error is no one's error.
      if (est.position_valid) {
        exy_sq += exy * exy;
        ++exy_n;
        result.estimate_error_xy_max = std::max(result.estimate_error_xy_max, exy);
      }
      if (est.height_valid) {
        ez_sq += ez * ez;
        ++ez_n;
        result.estimate_error_z_max = std::max(result.estimate_error_z_max, ez);
      }
      for (int i = 0; i < ef::kSourceCount; ++i) {
        if ((sources & (1u << static_cast<unsigned>(i))) != 0) result.source_active_fraction[static_cast<std::size_t>(i)] += 1.0;
      }
    }

    control::MissionEvent e;
    while (exec.pop_event(e)) result.events.push_back(e);

    // Tracking and per-waypoint errors against the truth.
    if (out.phase == control::FlightPhase::to_waypoint || out.phase == control::FlightPhase::at_waypoint) {
      const double err = (truth.position - (out.reference.position - estimate_offset)).norm();
      err_sq_sum += err * err;
      ++err_n;
      result.tracking_max = std::max(result.tracking_max, err);
    }
    if (out.phase == control::FlightPhase::at_waypoint && exec.waypoint_index() >= 0) {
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
      s.position_valid = est.position_valid;
      s.height_valid = est.height_valid;
      s.position_sigma = est.position_sigma;
      s.sources = sources;
      if (result.samples.size() < result.samples.capacity()) result.samples.push_back(s);
    }

    if (out.phase == control::FlightPhase::disarmed) {
      disarmed_for += hal::to_seconds(loop.period());
    }
    // Done: disarmed and the vehicle has come to rest (1.5 s lets the ARM7's
    // own emergency landing finish too), or out of time.
    const bool at_rest = truth.on_ground && !truth.motors_on;
    if ((out.phase == control::FlightPhase::disarmed && disarmed_for > 1.5 && at_rest) ||
        (out.phase == control::FlightPhase::disarmed && disarmed_for > 60) || now >= t_end) {
      loop.request_stop();
    }
  });
  loop.run();

  const hal::sim::TruthState& truth = vehicle.truth();
  result.control_cycles = loop.timing().cycles;
  result.duration_s = hal::to_seconds(clock.now() - t0);
  result.final_phase = exec.phase();
  result.reached_end = exec.phase() == control::FlightPhase::disarmed;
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
  result.commander = commander.counters();
  const double cycle_s = 1.0 / cfg.rate_hz;
  result.airborne_s = static_cast<double>(e_n) * cycle_s;
  result.position_invalid_s = static_cast<double>(e_n - exy_n) * cycle_s;
  result.height_invalid_s = static_cast<double>(e_n - ez_n) * cycle_s;
  if (exy_n > 0) result.estimate_error_xy_rms = std::sqrt(exy_sq / static_cast<double>(exy_n));
  if (ez_n > 0) result.estimate_error_z_rms = std::sqrt(ez_sq / static_cast<double>(ez_n));
  if (e_n > 0) {
    for (double& f : result.source_active_fraction) f /= static_cast<double>(e_n);
  }
  if (fused) {
    const ef::FusedEstimate& fe = world->loop.core().estimate();
    result.sources = fe.sources;
    result.estimation_cycles = world->loop.counters().cycles;
    result.estimator_resets = fe.reset_count;
    result.late_inputs = fe.late_inputs;
    result.sensor_stats = world->sensors.stats();
  }
  return result;
}

}  // namespace firmware::sim
