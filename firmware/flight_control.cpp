#include "firmware/flight_control.hpp"

#include <cstdio>

#include "firmware/attitude_command.hpp"

namespace firmware {

const char* to_string(FlightRequest r) {
  switch (r) {
    case FlightRequest::none: return "none";
    case FlightRequest::start: return "start";
    case FlightRequest::land: return "land";
    case FlightRequest::resume: return "resume";
    case FlightRequest::set_current: return "set current waypoint";
    case FlightRequest::hold: return "hold";
    case FlightRequest::arm: return "arm";
    case FlightRequest::take_off: return "take-off";
    case FlightRequest::disarm: return "disarm";
    case FlightRequest::force_disarm: return "forced disarm";
  }
  return "?";
}

FlightControl::FlightControl(const control::ExecutiveConfig& executive,
                             const control::LowLevelCommanderConfig& commander, FlightControlSources sources,
                             drivers::asctec::AsctecLink& link, const drivers::asctec::CommandScale& scale)
    : exec_(executive), commander_(commander), in_(sources), link_(link), scale_(scale) {}

bool FlightControl::devices_missing(FlightRequest r) {
  const std::uint32_t missing = missing_devices_.load(std::memory_order_acquire);
  if (missing == 0) return false;
  // "preflight: required device down: urg, camera" (no allocation: into the status's buffer).
  int n = std::snprintf(working_.refusal.data(), working_.refusal.size(), "preflight: required device down:");
  for (std::size_t i = 0; i < device_names_.size() && n > 0 && static_cast<std::size_t>(n) < working_.refusal.size(); ++i) {
    if ((missing & (1u << i)) == 0) continue;
    n += std::snprintf(working_.refusal.data() + n, working_.refusal.size() - static_cast<std::size_t>(n), " %s",
                       device_names_[i] != nullptr ? device_names_[i] : "?");
  }
  working_.refused = r;
  ++working_.refusals;
  return true;
}

void FlightControl::handle_request(hal::TimeNs now) {
  const std::uint64_t packed = request_.exchange(0, std::memory_order_acq_rel);
  const auto r = static_cast<FlightRequest>(packed & 0xFF);
  const auto ticket = static_cast<std::uint32_t>(packed >> 8);
  if (r == FlightRequest::none) return;
  auto answer = [&](bool ok, control::Refusal why) {
    answer_.store((static_cast<std::uint64_t>(ticket) << 16) | (static_cast<std::uint64_t>(ok ? 1 : 0) << 8) |
                      static_cast<std::uint8_t>(why),
                  std::memory_order_release);
  };
  bool ok = false;
  const char* why = "";
  control::Refusal kind = control::Refusal::not_now;
  const bool executive_says = r == FlightRequest::start || r == FlightRequest::arm || r == FlightRequest::take_off ||
                              r == FlightRequest::disarm || r == FlightRequest::force_disarm;
  switch (r) {
    case FlightRequest::start:
    case FlightRequest::arm:
    case FlightRequest::take_off:
      // The devices are a preflight check of whatever leaves the floor.
      if (!exec_.airborne() || !exec_.armed()) {
        if (devices_missing(r)) {
          answer(false, control::Refusal::preflight);
          return;
        }
      }
      if (r == FlightRequest::start) ok = exec_.start_mission(now, est_, health_);
      else if (r == FlightRequest::arm) ok = exec_.arm_standby(now, est_, health_);
      else ok = exec_.takeoff(now, est_, takeoff_height_.load(std::memory_order_relaxed));
      break;
    case FlightRequest::disarm:
    case FlightRequest::force_disarm:
      ok = exec_.request_disarm(now, est_, r == FlightRequest::force_disarm);
      break;
    case FlightRequest::land:
      ok = exec_.request_land(now, est_);
      if (!ok) why = "nothing to land (not flying, or landing already)";
      break;
    case FlightRequest::resume:
      ok = exec_.resume(now, est_, &why);
      break;
    case FlightRequest::hold:
      ok = exec_.request_hold(now, est_);
      if (!ok) why = "nothing to hold (not taking off or flying a mission leg, or held already)";
      break;
    case FlightRequest::set_current:
      ok = exec_.set_current(waypoint_request_.load(std::memory_order_relaxed), now, est_);
      if (!ok) why = "no such waypoint, or not now (landing, a failsafe or the pilot)";
      break;
    case FlightRequest::none: break;
  }
  if (executive_says && !ok) {
    why = exec_.refusal().data();
    kind = exec_.refusal_kind();
  }
  answer(ok, ok ? control::Refusal::none : kind);
  if (ok) return;
  working_.refused = r;
  std::snprintf(working_.refusal.data(), working_.refusal.size(), "%s", why);
  ++working_.refusals;
}

bool FlightControl::offer_mission(const control::Mission* m) noexcept {
  if (handover_.load(std::memory_order_acquire) == static_cast<std::uint8_t>(MissionHandover::offered)) return false;
  offered_ = m;
  handover_.store(static_cast<std::uint8_t>(MissionHandover::offered), std::memory_order_release);
  return true;
}

MissionHandover FlightControl::mission_handover() noexcept {
  const auto h = static_cast<MissionHandover>(handover_.load(std::memory_order_acquire));
  if (h == MissionHandover::accepted || h == MissionHandover::refused) {
    handover_.store(static_cast<std::uint8_t>(MissionHandover::idle), std::memory_order_relaxed);
  }
  return h;
}

void FlightControl::take_mission() {
  if (handover_.load(std::memory_order_acquire) != static_cast<std::uint8_t>(MissionHandover::offered)) return;
  const bool ok = exec_.adopt(offered_);
  handover_.store(static_cast<std::uint8_t>(ok ? MissionHandover::accepted : MissionHandover::refused),
                  std::memory_order_release);
}

void FlightControl::step(const hal::Tick& tick) {
  const hal::TimeNs now = tick.now;
  // What the vehicle knows and what the ARM7 reported.
  if (in_.estimate != nullptr) est_ = in_.estimate->read();
  msg::FlightStateSample fs;
  if (in_.flight_state != nullptr) {
    while (in_.flight_state->try_pop(fs)) {
      motors_running_ = fs.motors_on;
      have_flight_state_ = true;
    }
  }
  msg::BatteryVoltageSample b;
  if (in_.battery != nullptr) {
    while (in_.battery->try_pop(b)) {
      health_.battery_voltage = b.voltage_v;
      have_battery_ = true;
    }
  }
  const drivers::asctec::AsctecLinkStatus ls = link_.status();
  const bool alive = ls.state == drivers::asctec::AsctecLinkState::alive && have_flight_state_;
  if (alive) health_.last_autopilot_ns = now;
  if (est_.height_valid) health_.last_height_ns = est_.stamp;
  // Without a ground link the base-link rule cannot fire.
  health_.last_base_ns = base_link_.load(std::memory_order_acquire) ? base_last_.load(std::memory_order_acquire) : now;
  health_.motors_running = motors_running_;
  health_.serial_enabled = ls.serial_enabled;

  take_mission();
  handle_request(now);
  const control::ExecutiveOutput& out = exec_.step(now, est_, health_);
  const control::AutopilotReport ll{alive, ls.serial_enabled, motors_running_};
  const control::LowLevelCommand cmd = commander_.step(now, out.setpoint, out.commanding, ll);
  if (cmd.kind != control::LowLevelCommand::Kind::none) {
    if (link_.send_ctrl_input(ctrl_input(cmd, scale_))) {
      ++working_.commands_sent;
    } else {
      ++working_.commands_dropped;
    }
  }

  working_.t = now;
  ++working_.cycles;
  if (est_.position_valid) ++working_.cycles_position_valid;
  working_.phase = out.phase;
  working_.motors = commander_.state();
  working_.latched = out.latched;
  working_.latched_reasons = exec_.latched_reasons();
  working_.waypoint = exec_.waypoint_index();
  working_.armed = exec_.armed();
  working_.link_alive = alive;
  working_.motors_running = motors_running_;
  working_.serial_enabled = ls.serial_enabled;
  working_.position_valid = est_.position_valid;
  working_.battery_v = have_battery_ ? health_.battery_voltage : 0.0;
  working_.x = est_.position.x();
  working_.y = est_.position.y();
  working_.z = est_.position.z();
  working_.ref_x = out.reference.position.x();
  working_.ref_y = out.reference.position.y();
  working_.ref_z = out.reference.position.z();
  working_.ref_yaw = out.reference.yaw;
  status_.write(working_);
}

}  // namespace firmware
