#include "control/position/low_level_commander.hpp"

namespace control {

std::string_view to_string(MotorState s) {
  switch (s) {
    case MotorState::Off: return "off";
    case MotorState::Starting: return "starting";
    case MotorState::StartFailed: return "start-failed";
    case MotorState::Neutral: return "neutral";
    case MotorState::Running: return "running";
    case MotorState::Stopping: return "stopping";
  }
  return "?";
}

LowLevelCommand LowLevelCommander::step(hal::TimeNs now, const msg::AttitudeThrustSetpoint& setpoint, bool commanding,
                                        const AutopilotReport& ll) {
  using Kind = LowLevelCommand::Kind;
  LowLevelCommand out;
  const bool running = ll.motors_running;
  if (running != reported_running_) {
    if (running && state_ == MotorState::Starting) ++counters_.starts;
    if (!running && state_ == MotorState::Stopping) ++counters_.stops;
    if (!running && state_ == MotorState::Running) ++counters_.stopped_under_us;
    reported_running_ = running;
  }
  if (!ll.serial_enabled || !commanding) {
    // The pilot flies: nothing we send is obeyed. A sequence under way is
    // abandoned and decided again from what the ARM7 reports afterwards.
    if (!ll.serial_enabled) ++counters_.withheld_cycles;
    enter(running ? MotorState::Running : MotorState::Off, now);
    return out;
  }
  const bool want = setpoint.motors_on;
  const double in_state = hal::to_seconds(now - since_);
  switch (state_) {
    case MotorState::Off:
      if (!want) return out;
      if (running) {  // already running (the pilot started them, or we resumed)
        enter(MotorState::Running, now);
        break;
      }
      enter(MotorState::Starting, now);
      out.kind = Kind::StartStick;
      return out;
    case MotorState::Starting:
      if (running) {
        after_neutral_ = MotorState::Running;  // which stops them again if no longer wanted
        enter(MotorState::Neutral, now);
        out.kind = Kind::Neutral;
        return out;
      }
      if (!want) {
        enter(MotorState::Neutral, now);
        after_neutral_ = MotorState::Off;
        out.kind = Kind::Neutral;
        return out;
      }
      if (in_state > cfg_.start_timeout_s) {
        ++counters_.start_failures;
        enter(MotorState::StartFailed, now);
        out.kind = Kind::Neutral;
        return out;
      }
      out.kind = Kind::StartStick;
      return out;
    case MotorState::StartFailed:
      if (!want) enter(running ? MotorState::Running : MotorState::Off, now);
      return out;
    case MotorState::Neutral:
      if (in_state < cfg_.neutral_s) {
        out.kind = Kind::Neutral;
        return out;
      }
      enter(after_neutral_, now);
      return step(now, setpoint, commanding, ll);  // the next state decides this cycle
    case MotorState::Running:
      break;
    case MotorState::Stopping:
      if (!running) {
        after_neutral_ = MotorState::Off;
        enter(MotorState::Neutral, now);
        out.kind = Kind::Neutral;
        return out;
      }
      out.kind = Kind::StopStick;
      return out;
  }
  // Running.
  if (want) {
    out.kind = Kind::Setpoint;
    out.setpoint = setpoint;
    return out;
  }
  if (!running) {
    enter(MotorState::Off, now);
    return out;
  }
  enter(MotorState::Stopping, now);
  out.kind = Kind::StopStick;
  return out;
}

}  // namespace control
