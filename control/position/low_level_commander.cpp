#include "control/position/low_level_commander.hpp"

namespace control {

std::string_view to_string(MotorState s) {
  switch (s) {
    case MotorState::off: return "off";
    case MotorState::starting: return "starting";
    case MotorState::start_failed: return "start-failed";
    case MotorState::neutral: return "neutral";
    case MotorState::running: return "running";
    case MotorState::stopping: return "stopping";
  }
  return "?";
}

LowLevelCommand LowLevelCommander::step(hal::TimeNs now, const msg::AttitudeThrustSetpoint& setpoint, bool commanding,
                                        const AutopilotReport& ll) {
  using Kind = LowLevelCommand::Kind;
  LowLevelCommand out;
  const bool running = ll.motors_running;
  if (running != reported_running_) {
    if (running && state_ == MotorState::starting) ++counters_.starts;
    if (!running && state_ == MotorState::stopping) ++counters_.stops;
    if (!running && state_ == MotorState::running) ++counters_.stopped_under_us;
    reported_running_ = running;
  }
  if (!ll.serial_enabled || !commanding) {
    // The pilot flies: nothing we send is obeyed. A sequence under way is
    // abandoned and decided again from what the ARM7 reports afterwards.
    if (!ll.serial_enabled) ++counters_.withheld_cycles;
    enter(running ? MotorState::running : MotorState::off, now);
    return out;
  }
  const bool want = setpoint.motors_on;
  const double in_state = hal::to_seconds(now - since_);
  switch (state_) {
    case MotorState::off:
      if (!want) return out;
      if (running) {  // already running (the pilot started them, or we resumed)
        enter(MotorState::running, now);
        break;
      }
      enter(MotorState::starting, now);
      out.kind = Kind::start_stick;
      return out;
    case MotorState::starting:
      if (running) {
        after_neutral_ = MotorState::running;  // which stops them again if no longer wanted
        enter(MotorState::neutral, now);
        out.kind = Kind::neutral;
        return out;
      }
      if (!want) {
        enter(MotorState::neutral, now);
        after_neutral_ = MotorState::off;
        out.kind = Kind::neutral;
        return out;
      }
      if (in_state > cfg_.start_timeout_s) {
        ++counters_.start_failures;
        enter(MotorState::start_failed, now);
        out.kind = Kind::neutral;
        return out;
      }
      out.kind = Kind::start_stick;
      return out;
    case MotorState::start_failed:
      if (!want) enter(running ? MotorState::running : MotorState::off, now);
      return out;
    case MotorState::neutral:
      if (in_state < cfg_.neutral_s) {
        out.kind = Kind::neutral;
        return out;
      }
      enter(after_neutral_, now);
      return step(now, setpoint, commanding, ll);  // the next state decides this cycle
    case MotorState::running:
      break;
    case MotorState::stopping:
      if (!running) {
        after_neutral_ = MotorState::off;
        enter(MotorState::neutral, now);
        out.kind = Kind::neutral;
        return out;
      }
      out.kind = Kind::stop_stick;
      return out;
  }
  // Running.
  if (want) {
    out.kind = Kind::setpoint;
    out.setpoint = setpoint;
    return out;
  }
  if (!running) {
    enter(MotorState::off, now);
    return out;
  }
  enter(MotorState::stopping, now);
  out.kind = Kind::stop_stick;
  return out;
}

}  // namespace control
