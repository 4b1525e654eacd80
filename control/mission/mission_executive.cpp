#include "control/mission/mission_executive.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

namespace control {

std::string_view to_string(FlightPhase p) {
  switch (p) {
    case FlightPhase::idle: return "idle";
    case FlightPhase::arming: return "arming";
    case FlightPhase::taking_off: return "taking-off";
    case FlightPhase::to_waypoint: return "to-waypoint";
    case FlightPhase::at_waypoint: return "at-waypoint";
    case FlightPhase::landing: return "landing";
    case FlightPhase::failsafe_hold: return "failsafe-hold";
    case FlightPhase::failsafe_land: return "failsafe-land";
    case FlightPhase::descend_blind: return "descend-blind";
    case FlightPhase::pilot_control: return "pilot-control";
    case FlightPhase::disarmed: return "disarmed";
    case FlightPhase::armed_idle: return "armed-idle";
    case FlightPhase::holding: return "holding";
  }
  return "?";
}

std::string_view to_string(Refusal r) {
  switch (r) {
    case Refusal::none: return "none";
    case Refusal::preflight: return "preflight";
    case Refusal::not_now: return "not-now";
    case Refusal::invalid: return "invalid";
    case Refusal::in_air: return "in-air";
  }
  return "?";
}

std::string_view to_string(EventKind k) {
  switch (k) {
    case EventKind::phase_changed: return "phase";
    case EventKind::waypoint_reached: return "waypoint-reached";
    case EventKind::capture_request: return "capture";
    case EventKind::warning: return "warning";
    case EventKind::failsafe: return "failsafe";
    case EventKind::touchdown: return "touchdown";
    case EventKind::pilot_took_over: return "pilot-took-over";
    case EventKind::pilot_released: return "pilot-released";
    case EventKind::resumed: return "resumed";
    case EventKind::land_requested: return "land-requested";
    case EventKind::hold_requested: return "hold-requested";
    case EventKind::takeoff_requested: return "takeoff-requested";
    case EventKind::disarm_requested: return "disarm-requested";
    case EventKind::idle_timeout: return "idle-timeout";
  }
  return "?";
}

MissionExecutive::MissionExecutive(const ExecutiveConfig& cfg)
    : cfg_(cfg),
      controller_(cfg.controller),
      reference_(cfg.limits),
      events_(std::bit_ceil(std::max<std::uint32_t>(cfg.event_capacity, 2))) {
  mission_.waypoints.reserve(limits().max_waypoints);
}

MissionLimits MissionExecutive::limits() const {
  MissionLimits limits;
  limits.fence = cfg_.failsafe.fence;
  limits.min_height = cfg_.min_height;
  limits.max_speed = cfg_.controller.max_speed_xy;
  return limits;
}

bool MissionExecutive::adopt(const Mission* validated) {
  if (armed()) return false;
  if (validated == nullptr) {
    loaded_ = false;
    mission_.waypoints.clear();
    first_waypoint_ = 0;
    return true;
  }
  if (validated->waypoints.size() > mission_.waypoints.capacity()) return false;
  mission_.takeoff_height = validated->takeoff_height;
  mission_.speed = validated->speed;
  mission_.land = validated->land;
  mission_.waypoints.assign(validated->waypoints.begin(), validated->waypoints.end());  // within the capacity
  loaded_ = true;
  first_waypoint_ = 0;
  return true;
}

bool MissionExecutive::set_current(int waypoint, hal::TimeNs now, const msg::VehicleEstimate& est) {
  if (!loaded_ || waypoint < 0 || waypoint >= static_cast<int>(mission_.waypoints.size())) return false;
  switch (phase_) {
    case FlightPhase::idle:
    case FlightPhase::disarmed:
    case FlightPhase::arming:
    case FlightPhase::armed_idle:
    case FlightPhase::holding:
    case FlightPhase::taking_off: first_waypoint_ = waypoint; return true;
    case FlightPhase::to_waypoint:
    case FlightPhase::at_waypoint: go_to_waypoint(waypoint, now, est); return true;
    default: return false;  // landing, a failsafe or the pilot: not now
  }
}

Eigen::Vector3d MissionExecutive::waypoint_position(int i) const {
  const Waypoint& w = mission_.waypoints[static_cast<std::size_t>(i)];
  return {w.x, w.y, w.z};
}

void MissionExecutive::emit(EventKind k, hal::TimeNs now, const msg::VehicleEstimate& est, int wp) {
  emit(k, now, est, wp, latched_, latched_reasons_);
}

void MissionExecutive::emit(EventKind k, hal::TimeNs now, const msg::VehicleEstimate& est, int wp, FailsafeAction a,
                            std::uint32_t reasons) {
  MissionEvent e;
  e.t = now;
  e.kind = k;
  e.phase = phase_;
  e.waypoint = wp;
  e.position = est.position;
  e.roll = est.roll;
  e.pitch = est.pitch;
  e.yaw = est.yaw;
  if (wp >= 0 && wp < static_cast<int>(mission_.waypoints.size())) e.error = est.position - waypoint_position(wp);
  e.action = a;
  e.reasons = reasons;
  events_.try_push(e);  // a full ring counts the drop; the flight goes on
}

void MissionExecutive::set_phase(FlightPhase p, hal::TimeNs now, const msg::VehicleEstimate& est) {
  phase_ = p;
  paused_ = false;  // a hold lasts only within its phase
  phase_since_ = now;
  emit(EventKind::phase_changed, now, est, wp_index_);
}

hal::kit::Status MissionExecutive::load(const Mission& mission) {
  using hal::kit::Errc;
  using hal::kit::Error;
  if (armed()) return Error{Errc::failed_precondition, "mission rejected: the executive is flying one"};
  const hal::kit::Status valid = validate_mission(mission, limits());
  if (!valid) return Error{Errc::invalid_argument, "mission rejected: " + valid.error().message()};
  mission_ = mission;
  loaded_ = true;
  first_waypoint_ = 0;
  return {};
}

bool MissionExecutive::refuse_as(Refusal kind, const char* what) {
  refusal_kind_ = kind;
  std::snprintf(refusal_.data(), refusal_.size(), "%s", what);
  return false;
}

bool MissionExecutive::refuse(const char* what, std::uint32_t reasons) {
  refusal_kind_ = Refusal::preflight;
  int n = std::snprintf(refusal_.data(), refusal_.size(), "preflight: %s", what);
  if (reasons != kReasonNone && n > 0 && static_cast<std::size_t>(n) < refusal_.size()) {
    describe_reasons(reasons, refusal_.data() + n, refusal_.size() - static_cast<std::size_t>(n));
  }
  return false;
}

bool MissionExecutive::arm(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health) {
  refusal_[0] = '\0';
  refusal_kind_ = Refusal::none;
  if (armed()) return refuse_as(Refusal::not_now, "preflight: the executive is flying already");
  if (!loaded_) return refuse_as(Refusal::not_now, "preflight: no mission loaded");
  if (!preflight(now, est, health)) return false;
  begin_arming(now, est, health, false);
  return true;
}

bool MissionExecutive::arm_standby(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health) {
  refusal_[0] = '\0';
  refusal_kind_ = Refusal::none;
  if (armed()) return refuse_as(Refusal::not_now, "arm: armed already");
  if (!preflight(now, est, health)) return false;
  begin_arming(now, est, health, true);
  return true;
}

bool MissionExecutive::preflight(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health) {
  FailsafeInput in;
  in.now = now;
  in.flying = false;
  in.estimate = est;
  in.last_height_ns = health.last_height_ns;
  in.last_autopilot_ns = health.last_autopilot_ns;
  in.last_base_ns = health.last_base_ns;
  in.battery_voltage = health.battery_voltage;
  const FailsafeDecision d = evaluate_failsafe(in, cfg_.failsafe);
  if (d.reasons != kReasonNone) return refuse("", d.reasons);
  if (!health.serial_enabled) return refuse("the pilot's serial switch is off (the autopilot would not obey)");
  if (est.position.z() > 0.3 || (est.height_valid && est.height > 0.3)) return refuse("not on the floor");
  if (!cfg_.failsafe.fence.contains(Eigen::Vector3d(est.position.x(), est.position.y(), cfg_.min_height))) {
    return refuse("outside the geofence");
  }
  return true;
}

void MissionExecutive::begin_arming(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health,
                                    bool standby) {
  ReferenceLimits lim = cfg_.limits;
  if (loaded_) lim.speed_xy = std::min(lim.speed_xy, mission_.speed);
  reference_.set_limits(lim);
  reference_.reset_to(est.position, est.yaw);
  controller_.reset_integral();
  last_reset_count_ = est.reset_count;
  latched_ = in_force_ = FailsafeAction::none;
  latched_reasons_ = warned_reasons_ = 0;
  blind_good_s_ = 0;
  airborne_ = false;
  wp_index_ = -1;
  captures_ = 0;
  have_last_now_ = false;
  motors_since_ = health.motors_running ? now : -1;
  interrupted_ = FlightPhase::idle;
  pilot_released_ = land_on_resume_ = false;
  standby_ = standby;
  takeoff_only_ = false;
  takeoff_target_ = loaded_ ? mission_.takeoff_height : cfg_.default_takeoff_height;
  set_phase(FlightPhase::arming, now, est);
}

bool MissionExecutive::takeoff(hal::TimeNs now, const msg::VehicleEstimate& est, double height) {
  refusal_[0] = '\0';
  refusal_kind_ = Refusal::none;
  if (phase_ == FlightPhase::arming && standby_) return refuse_as(Refusal::not_now, "take-off: still arming (motors starting)");
  if (phase_ != FlightPhase::armed_idle) return refuse_as(Refusal::not_now, "take-off: arm first (armed on the floor only)");
  const double h = std::isnan(height) ? (loaded_ ? mission_.takeoff_height : cfg_.default_takeoff_height) : height;
  if (!std::isfinite(h) || h < cfg_.min_height) {
    char text[96];
    std::snprintf(text, sizeof text, "take-off: height %.2f m below the lowest %.2f m", h, cfg_.min_height);
    return refuse_as(Refusal::invalid, text);
  }
  if (!cfg_.failsafe.fence.contains(Eigen::Vector3d(est.position.x(), est.position.y(), h))) {
    char text[96];
    std::snprintf(text, sizeof text, "take-off: %.2f m is outside the geofence", h);
    return refuse_as(Refusal::invalid, text);
  }
  takeoff_only_ = true;
  takeoff_target_ = h;
  reference_.reset_to(est.position, est.yaw);
  reference_.go_to(Eigen::Vector3d(est.position.x(), est.position.y(), h), est.yaw);
  emit(EventKind::takeoff_requested, now, est, -1);
  set_phase(FlightPhase::taking_off, now, est);
  return true;
}

bool MissionExecutive::start_mission(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health) {
  switch (phase_) {
    case FlightPhase::idle:
    case FlightPhase::disarmed: return arm(now, est, health);
    case FlightPhase::armed_idle:
    case FlightPhase::holding: break;
    default:
      return refuse_as(Refusal::not_now, "mission start: flying already (or landing, a failsafe, the pilot)");
  }
  refusal_[0] = '\0';
  refusal_kind_ = Refusal::none;
  if (!loaded_ || mission_.waypoints.empty()) return refuse_as(Refusal::not_now, "mission start: no mission loaded");
  ReferenceLimits lim = cfg_.limits;
  lim.speed_xy = std::min(lim.speed_xy, mission_.speed);
  reference_.set_limits(lim);
  takeoff_only_ = false;
  if (phase_ == FlightPhase::holding) {
    go_to_waypoint(first_waypoint_, now, est);
    return true;
  }
  takeoff_target_ = mission_.takeoff_height;
  reference_.reset_to(est.position, est.yaw);
  reference_.go_to(Eigen::Vector3d(est.position.x(), est.position.y(), takeoff_target_), est.yaw);
  set_phase(FlightPhase::taking_off, now, est);
  return true;
}

bool MissionExecutive::request_disarm(hal::TimeNs now, const msg::VehicleEstimate& est, bool force) {
  refusal_[0] = '\0';
  refusal_kind_ = Refusal::none;
  if (!armed()) return refuse_as(Refusal::not_now, "disarm: not armed");
  if (phase_ == FlightPhase::pilot_control) return refuse_as(Refusal::not_now, "disarm: the safety pilot flies");
  if (airborne_ && !force) return refuse_as(Refusal::in_air, "disarm: in the air (land, or force with 21196)");
  emit(EventKind::disarm_requested, now, est, wp_index_, airborne_ ? FailsafeAction::disarm : FailsafeAction::none, 0);
  set_phase(FlightPhase::disarmed, now, est);
  return true;
}

hal::kit::Status MissionExecutive::start(const Mission& mission, hal::TimeNs now, const msg::VehicleEstimate& est,
                                         const HealthInputs& health) {
  using hal::kit::Errc;
  using hal::kit::Error;
  if (armed()) return Error{Errc::failed_precondition, "preflight: the executive is flying already"};
  if (hal::kit::Status loaded = load(mission); !loaded) return loaded;
  if (!arm(now, est, health)) return Error{Errc::failed_precondition, refusal()};
  return {};
}

void MissionExecutive::go_to_waypoint(int i, hal::TimeNs now, const msg::VehicleEstimate& est) {
  wp_index_ = i;
  reached_ = false;
  captured_ = false;
  reference_arrived_ = -1;
  reference_.go_to(waypoint_position(i), mission_.waypoints[static_cast<std::size_t>(i)].yaw);
  set_phase(FlightPhase::to_waypoint, now, est);
}

void MissionExecutive::begin_landing(FlightPhase p, hal::TimeNs now, const msg::VehicleEstimate& est) {
  reference_.brake();
  descending_ = false;
  slow_descent_ = false;
  aligning_ = false;
  aligning_s_ = 0;
  touchdown_timer_ = 0;
  set_phase(p, now, est);
}

void MissionExecutive::after_waypoint(hal::TimeNs now, const msg::VehicleEstimate& est) {
  const int n = static_cast<int>(mission_.waypoints.size());
  if (wp_index_ + 1 < n) {
    go_to_waypoint(wp_index_ + 1, now, est);
  } else if (mission_.land) {
    begin_landing(FlightPhase::landing, now, est);
  }
  // else: the mission ends holding at its last waypoint.
}

void MissionExecutive::apply_failsafe(const FailsafeDecision& d, hal::TimeNs now, const msg::VehicleEstimate& est) {
  const std::uint32_t fresh = d.reasons & ~warned_reasons_;
  if (fresh != 0) {
    warned_reasons_ |= d.reasons;
    emit(EventKind::warning, now, est, wp_index_, d.action, fresh);
  }
  if (d.action <= in_force_) return;
  in_force_ = d.action;
  latched_ = std::max(latched_, d.action);
  latched_reasons_ |= d.reasons;
  if (in_force_ <= FailsafeAction::warn) return;
  emit(EventKind::failsafe, now, est, wp_index_);
  if (!airborne_) {  // still on the floor: abort the take-off
    set_phase(FlightPhase::disarmed, now, est);
    return;
  }
  switch (in_force_) {
    case FailsafeAction::hold:
      if (phase_ == FlightPhase::taking_off || phase_ == FlightPhase::to_waypoint || phase_ == FlightPhase::at_waypoint ||
          phase_ == FlightPhase::holding) {
        reference_.brake();
        hold_since_ = now;
        set_phase(FlightPhase::failsafe_hold, now, est);
      }
      break;
    case FailsafeAction::land_here:
      if (phase_ != FlightPhase::landing && phase_ != FlightPhase::failsafe_land &&
          phase_ != FlightPhase::descend_blind && phase_ != FlightPhase::disarmed) {
        begin_landing(FlightPhase::failsafe_land, now, est);
      }
      break;
    case FailsafeAction::descend_blind:
      blind_height_start_ = est.height_valid ? est.height : std::max(0.0, est.position.z());
      blind_have_height_ = false;
      blind_good_s_ = 0;
      touchdown_timer_ = 0;
      set_phase(FlightPhase::descend_blind, now, est);
      break;
    case FailsafeAction::disarm:
      set_phase(FlightPhase::disarmed, now, est);
      break;
    default:
      break;
  }
}

bool MissionExecutive::touchdown(const msg::VehicleEstimate& est, double height, double dt) {
  const bool pressing = reference_.current().position.z() < height - 0.1;
  if (height < cfg_.touchdown_height && std::abs(est.velocity.z()) < cfg_.touchdown_speed && pressing) {
    touchdown_timer_ += dt;
  } else {
    touchdown_timer_ = 0;
  }
  return touchdown_timer_ >= cfg_.touchdown_s;
}

msg::AttitudeThrustSetpoint MissionExecutive::blind_step(const msg::VehicleEstimate& est, const HealthInputs& health,
                                                    hal::TimeNs now, double dt) {
  msg::AttitudeThrustSetpoint sp;
  sp.motors_on = true;
  const double hover = controller_.hover_thrust();
  const bool height_ok =
      est.height_valid && hal::to_seconds(now - health.last_height_ns) <= cfg_.failsafe.height_timeout_s;
  if (height_ok) {
    // Level, and descend at the slow landing speed on the laser height alone.
    const double h = est.height;
    if (!blind_have_height_) {
      blind_last_height_ = h;
      blind_vz_ = 0;
      blind_have_height_ = true;
    } else {
      const double raw = (h - blind_last_height_) / dt;
      blind_last_height_ = h;
      blind_vz_ += dt / (0.1 + dt) * (raw - blind_vz_);
    }
    const double a = cfg_.controller.kv_z * (-cfg_.land_speed_low - blind_vz_);
    sp.thrust = std::clamp(hover * (kGravity + a) / kGravity, cfg_.controller.min_thrust, cfg_.controller.max_thrust);
    if (h < cfg_.touchdown_height && std::abs(blind_vz_) < cfg_.touchdown_speed) {
      touchdown_timer_ += dt;
    } else {
      touchdown_timer_ = 0;
    }
    if (touchdown_timer_ >= cfg_.touchdown_s) {
      emit(EventKind::touchdown, now, est, wp_index_);
      set_phase(FlightPhase::disarmed, now, est);
      sp = msg::AttitudeThrustSetpoint{};
    }
    return sp;
  }
  // No height either: open loop, a little below hover, for the time a fall
  // from the last known height takes at that deficit, plus a margin.
  blind_have_height_ = false;
  sp.thrust = hover * cfg_.blind_thrust_factor;
  const double deficit = kGravity * (1 - cfg_.blind_thrust_factor);
  const double duration = std::sqrt(2 * std::max(blind_height_start_, 0.5) / deficit) + cfg_.blind_extra_s;
  if (hal::to_seconds(now - phase_since_) > duration) {
    emit(EventKind::touchdown, now, est, wp_index_);
    set_phase(FlightPhase::disarmed, now, est);
    sp = msg::AttitudeThrustSetpoint{};
  }
  return sp;
}

void MissionExecutive::pilot_step(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health) {
  const bool flying_phase = phase_ != FlightPhase::idle && phase_ != FlightPhase::disarmed;
  if (flying_phase && phase_ != FlightPhase::pilot_control && !health.serial_enabled) {
    interrupted_ = phase_;
    pilot_released_ = false;
    emit(EventKind::pilot_took_over, now, est, wp_index_);
    // On the floor the take-off is simply abandoned; in the air the pilot flies.
    set_phase(airborne_ ? FlightPhase::pilot_control : FlightPhase::disarmed, now, est);
    return;
  }
  if (phase_ != FlightPhase::pilot_control) return;
  if (health.serial_enabled && !pilot_released_) {
    // Back to us: hold where the vehicle is until resume().
    pilot_released_ = true;
    reference_.reset_to(est.position, est.yaw);
    reference_.brake();
    controller_.reset_integral();
    emit(EventKind::pilot_released, now, est, wp_index_);
  } else if (!health.serial_enabled && pilot_released_) {
    pilot_released_ = false;
    emit(EventKind::pilot_took_over, now, est, wp_index_);
  }
  // The pilot landed and stopped the motors: the flight is over.
  if (!health.motors_running && est.position.z() < cfg_.touchdown_height) {
    emit(EventKind::touchdown, now, est, wp_index_);
    set_phase(FlightPhase::disarmed, now, est);
  }
}

bool MissionExecutive::resume(hal::TimeNs now, const msg::VehicleEstimate& est, const char** why) {
  auto refuse = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (paused_) {
    emit(EventKind::resumed, now, est, wp_index_);
    paused_ = false;
    if (phase_ == FlightPhase::taking_off || wp_index_ < 0) {
      reference_.go_to(Eigen::Vector3d(est.position.x(), est.position.y(), takeoff_target_), est.yaw);
    } else {
      go_to_waypoint(wp_index_, now, est);  // flying to it again, or holding at it from the start of its hold
    }
    return true;
  }
  if (phase_ != FlightPhase::pilot_control) return refuse("the mission is neither held nor interrupted by the pilot");
  if (!pilot_released_) return refuse("the pilot's serial switch is still off");
  emit(EventKind::resumed, now, est, wp_index_);
  reference_.reset_to(est.position, est.yaw);
  const FlightPhase was = interrupted_;
  if (land_on_resume_ || was == FlightPhase::landing || was == FlightPhase::failsafe_land) {
    begin_landing(was == FlightPhase::failsafe_land ? FlightPhase::failsafe_land : FlightPhase::landing, now, est);
  } else if (was == FlightPhase::descend_blind) {
    blind_height_start_ = est.height_valid ? est.height : std::max(0.0, est.position.z());
    blind_have_height_ = false;
    touchdown_timer_ = 0;
    set_phase(FlightPhase::descend_blind, now, est);
  } else if (was == FlightPhase::failsafe_hold) {
    reference_.brake();
    hold_since_ = now;
    set_phase(FlightPhase::failsafe_hold, now, est);
  } else if (was == FlightPhase::taking_off || was == FlightPhase::holding || wp_index_ < 0) {
    // Climbing, or holding after a take-off (which the climb ends in again).
    reference_.go_to(Eigen::Vector3d(est.position.x(), est.position.y(), takeoff_target_), est.yaw);
    set_phase(FlightPhase::taking_off, now, est);
  } else {
    go_to_waypoint(wp_index_, now, est);  // the waypoint it was flying to or holding at, again
  }
  return true;
}

bool MissionExecutive::request_hold(hal::TimeNs now, const msg::VehicleEstimate& est) {
  if (paused_) return false;
  if (phase_ != FlightPhase::taking_off && phase_ != FlightPhase::to_waypoint && phase_ != FlightPhase::at_waypoint) {
    return false;
  }
  reference_.brake();
  paused_ = true;
  emit(EventKind::hold_requested, now, est, wp_index_);
  return true;
}

bool MissionExecutive::request_land(hal::TimeNs now, const msg::VehicleEstimate& est) {
  switch (phase_) {
    case FlightPhase::idle:
    case FlightPhase::disarmed:
    case FlightPhase::landing:
    case FlightPhase::failsafe_land:
    case FlightPhase::descend_blind:
      return false;
    case FlightPhase::pilot_control:
      if (land_on_resume_) return false;
      land_on_resume_ = true;
      emit(EventKind::land_requested, now, est, wp_index_);
      return true;
    default:
      break;
  }
  emit(EventKind::land_requested, now, est, wp_index_);
  if (!airborne_) {
    set_phase(FlightPhase::disarmed, now, est);
  } else {
    begin_landing(FlightPhase::landing, now, est);
  }
  return true;
}

const ExecutiveOutput& MissionExecutive::step(hal::TimeNs now, const msg::VehicleEstimate& est,
                                              const HealthInputs& health) {
  double dt = have_last_now_ ? hal::to_seconds(now - last_now_) : 0.005;
  if (dt <= 0) dt = 1e-4;
  dt = std::min(dt, 0.1);
  last_now_ = now;
  have_last_now_ = true;

  // An estimator reset moves the reference with the estimate: no jump in the error.
  if (est.reset_count != last_reset_count_) {
    reference_.shift(est.reset_delta);
    last_reset_count_ = est.reset_count;
  }

  pilot_step(now, est, health);
  const bool pilot_flies = phase_ == FlightPhase::pilot_control && !pilot_released_;

  out_.failsafe = FailsafeDecision{};
  if (phase_ != FlightPhase::idle && phase_ != FlightPhase::disarmed && !pilot_flies) {
    FailsafeInput in;
    in.now = now;
    in.flying = true;  // armed: the executive itself treats "not yet airborne" (abort)
    in.estimate = est;
    in.last_height_ns = health.last_height_ns;
    in.last_autopilot_ns = health.last_autopilot_ns;
    in.last_base_ns = health.last_base_ns;
    in.battery_voltage = health.battery_voltage;
    out_.failsafe = evaluate_failsafe(in, cfg_.failsafe);
    apply_failsafe(out_.failsafe, now, est);
  }

  if (!airborne_ && phase_ == FlightPhase::taking_off && est.position.z() > cfg_.airborne_height) airborne_ = true;

  msg::AttitudeThrustSetpoint sp;
  bool controlled = false;
  switch (phase_) {
    case FlightPhase::idle:
    case FlightPhase::disarmed:
      break;
    case FlightPhase::arming:
      sp.motors_on = true;
      sp.thrust = cfg_.idle_thrust;
      if (!health.motors_running) {
        motors_since_ = -1;
        if (hal::to_seconds(now - phase_since_) > cfg_.motor_start_timeout_s) {
          emit(EventKind::failsafe, now, est, wp_index_, FailsafeAction::disarm, kMotorsDidNotStart);
          set_phase(FlightPhase::disarmed, now, est);
          sp = msg::AttitudeThrustSetpoint{};
        }
        break;
      }
      if (motors_since_ < 0) motors_since_ = now;
      if (hal::to_seconds(now - motors_since_) >= cfg_.arming_s) {
        reference_.reset_to(est.position, est.yaw);
        if (standby_) {
          set_phase(FlightPhase::armed_idle, now, est);  // idle on the floor until a take-off
          break;
        }
        reference_.go_to(Eigen::Vector3d(est.position.x(), est.position.y(), takeoff_target_), est.yaw);
        set_phase(FlightPhase::taking_off, now, est);
      }
      break;
    case FlightPhase::armed_idle:
      // Motors at idle, nothing climbs. The motors stopped under us (the
      // pilot, the autopilot), or nobody took off in time: disarmed.
      if (!health.motors_running) {
        set_phase(FlightPhase::disarmed, now, est);
        break;
      }
      if (cfg_.armed_idle_timeout_s > 0 && hal::to_seconds(now - phase_since_) >= cfg_.armed_idle_timeout_s) {
        emit(EventKind::idle_timeout, now, est, wp_index_);
        set_phase(FlightPhase::disarmed, now, est);
        break;
      }
      sp.motors_on = true;
      sp.thrust = cfg_.idle_thrust;
      break;
    case FlightPhase::taking_off:
      controlled = true;
      if (paused_) break;  // holding where it braked
      if (reference_.settled() && std::abs(est.position.z() - takeoff_target_) < cfg_.waypoint_tolerance &&
          airborne_) {
        if (takeoff_only_) {
          set_phase(FlightPhase::holding, now, est);  // the reference holds at the take-off point
        } else {
          go_to_waypoint(first_waypoint_, now, est);
        }
      }
      break;
    case FlightPhase::holding:
      controlled = true;
      break;
    case FlightPhase::to_waypoint: {
      controlled = true;
      if (paused_ || !reference_.settled()) break;
      if (reference_arrived_ < 0) reference_arrived_ = now;
      const Eigen::Vector3d err = est.position - waypoint_position(wp_index_);
      const bool late = hal::to_seconds(now - reference_arrived_) > cfg_.arrival_timeout_s;
      if (err.norm() < cfg_.waypoint_tolerance || late) {
        if (late) emit(EventKind::warning, now, est, wp_index_);
        emit(EventKind::waypoint_reached, now, est, wp_index_);
        hold_since_ = now;
        set_phase(FlightPhase::at_waypoint, now, est);
      }
      break;
    }
    case FlightPhase::at_waypoint: {
      controlled = true;
      if (paused_) break;
      const Waypoint& w = mission_.waypoints[static_cast<std::size_t>(wp_index_)];
      const Eigen::Vector3d err = est.position - waypoint_position(wp_index_);
      const bool level = std::abs(est.roll) < cfg_.capture_max_tilt && std::abs(est.pitch) < cfg_.capture_max_tilt;
      if (w.capture && !captured_ && err.norm() < cfg_.capture_tolerance && est.velocity.norm() < cfg_.capture_speed &&
          level) {
        emit(EventKind::capture_request, now, est, wp_index_);
        captured_ = true;
        ++captures_;
      }
      const double held = hal::to_seconds(now - hold_since_);
      const bool last_and_stay = wp_index_ + 1 == static_cast<int>(mission_.waypoints.size()) && !mission_.land;
      if (held >= w.hold_s && !last_and_stay && (!w.capture || captured_ || held >= w.hold_s + 5.0)) {
        if (w.capture && !captured_) {  // never settled that well: capture anyway, tagged with the actual pose
          emit(EventKind::capture_request, now, est, wp_index_);
          captured_ = true;
          ++captures_;
        }
        after_waypoint(now, est);
      }
      break;
    }
    case FlightPhase::failsafe_hold:
      controlled = true;
      if (hal::to_seconds(now - hold_since_) >= cfg_.hold_timeout_s) begin_landing(FlightPhase::failsafe_land, now, est);
      break;
    case FlightPhase::landing:
    case FlightPhase::failsafe_land:
      controlled = true;
      if (!descending_ && reference_.mode() == ReferenceGenerator::Mode::hold) {
        descending_ = true;
        reference_.set_velocity(Eigen::Vector3d(0, 0, -cfg_.land_speed));
      }
      if (descending_ && !slow_descent_ && est.position.z() < cfg_.land_slow_height) {
        slow_descent_ = true;
        reference_.set_velocity(Eigen::Vector3d(0, 0, -cfg_.land_speed_low));
      }
      if (slow_descent_) {
        // Set down where the landing point is, not where a gust has pushed
        // the vehicle: the reference keeps the point's x-y, so the distance
        // to it is the estimate's distance from the reference.
        const double off = (est.position.head<2>() - reference_.current().position.head<2>()).norm();
        const bool align = aligning_s_ < cfg_.land_align_max_s &&
                           (aligning_ ? off > cfg_.land_align_back : off > cfg_.land_align_off);
        if (align != aligning_) {
          aligning_ = align;
          if (align) {
            // Stop at the vehicle's height, not at the reference's (which
            // leads it down by the tracking lag), over the landing point.
            const Reference& r = reference_.current();
            reference_.reset_to(Eigen::Vector3d(r.position.x(), r.position.y(), est.position.z()), r.yaw);
          } else {
            reference_.set_velocity(Eigen::Vector3d(0, 0, -cfg_.land_speed_low));
          }
        }
        if (aligning_) aligning_s_ += dt;
      }
      if (touchdown(est, est.position.z(), dt)) {
        emit(EventKind::touchdown, now, est, wp_index_);
        set_phase(FlightPhase::disarmed, now, est);
        controlled = false;
      }
      break;
    case FlightPhase::descend_blind:
      // The position is back (valid, fresh, and nothing else demands the
      // blind descent) for blind_recover_s: land under control where the
      // vehicle is. The descent in force becomes LandHere, so a new loss
      // descends blind again; latched_failsafe() keeps the most severe.
      blind_good_s_ = est.position_valid && out_.failsafe.action < FailsafeAction::descend_blind ? blind_good_s_ + dt : 0;
      if (cfg_.blind_recover_s > 0 && blind_good_s_ >= cfg_.blind_recover_s) {
        in_force_ = FailsafeAction::land_here;  // the decision is below DescendBlind: nothing worse applies
        emit(EventKind::failsafe, now, est, wp_index_, in_force_, out_.failsafe.reasons);
        reference_.reset_to(est.position, est.yaw);
        controller_.reset_integral();
        begin_landing(FlightPhase::failsafe_land, now, est);
        controlled = true;
        break;
      }
      sp = blind_step(est, health, now, dt);
      break;
    case FlightPhase::pilot_control:
      controlled = pilot_released_;  // holding where the pilot gave it back
      break;
  }

  if (controlled) {
    const Reference& ref = reference_.step(dt);
    const bool integrate = airborne_ && est.position.z() > 0.1;
    sp = controller_.step(ref, est, dt, integrate);
  }
  out_.setpoint = sp;
  out_.reference = reference_.current();
  out_.phase = phase_;
  out_.latched = latched_;
  out_.commanding = !pilot_flies;
  return out_;
}

}  // namespace control
