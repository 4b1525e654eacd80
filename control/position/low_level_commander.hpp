#pragma once
// What goes to the AscTec low-level processor each control cycle: the
// executive's setpoint while the motors run, and around it the stick
// sequences with which the ARM7 starts and stops its motors.
//
// The ARM7 starts and stops its motors exactly as it does from the RC:
// thrust at minimum with the yaw stick full negative starts them, full
// positive stops them, and a neutral command must follow each (going from
// full negative straight to full positive is not taken as a new toggle).
// The ARM7 obeys serial commands only while the safety pilot's serial-enable
// switch (RC channel 5) is on; while it is off nothing is sent.
//
//   Off --setpoint wants motors--> Starting (start stick until the ARM7
//   reports its motors running) --> Neutral --> Running (the setpoint)
//   --setpoint motors off--> Stopping (stop stick until it reports them off)
//   --> Neutral --> Off
// A start that is not confirmed within start_timeout_s ends in StartFailed
// (nothing sent until the setpoint stops asking for motors); the executive
// gives up the take-off on its own timeout.
//
// A pure state machine of (time, setpoint, what the ARM7 reports): no I/O,
// no allocation, tested on the host without a vehicle.
#include <cstdint>
#include <string_view>

#include "hal/msg/setpoint.hpp"
#include "hal/time.hpp"

namespace control {

// What the ARM7 last reported (the AscTec link's status).
struct AutopilotReport {
  bool link_alive = false;      // frames arriving
  bool serial_enabled = false;  // the pilot's switch: serial commands obeyed
  bool motors_running = false;  // LL_STATUS
};

enum class MotorState : std::uint8_t { off, starting, start_failed, neutral, running, stopping };
std::string_view to_string(MotorState s);

// What to send this cycle.
struct LowLevelCommand {
  enum class Kind : std::uint8_t {
    none,       // send nothing
    setpoint,   // the attitude/thrust setpoint
    start_stick, // thrust minimum, yaw full negative
    stop_stick,  // thrust minimum, yaw full positive
    neutral,    // thrust minimum, sticks centred
  };
  Kind kind = Kind::none;
  msg::AttitudeThrustSetpoint setpoint;  // Kind::setpoint only
};

struct LowLevelCommanderConfig {
  double neutral_s = 0.2;        // neutral after a start or a stop
  double start_timeout_s = 3.0;  // the ARM7 must report its motors running by then
};

struct LowLevelCommanderCounters {
  std::uint32_t starts = 0;          // starts confirmed by the ARM7
  std::uint32_t stops = 0;           // stops confirmed by the ARM7
  std::uint32_t start_failures = 0;  // never confirmed within start_timeout_s
  std::uint32_t stopped_under_us = 0;  // motors reported off while we flew them
  std::uint64_t withheld_cycles = 0;  // cycles with nothing sent because the pilot's switch was off
};

class LowLevelCommander {
 public:
  explicit LowLevelCommander(const LowLevelCommanderConfig& cfg = {}) : cfg_(cfg) {}

  // One control cycle. `commanding` is false while the executive lets the
  // pilot fly (ExecutiveOutput::commanding).
  LowLevelCommand step(hal::TimeNs now, const msg::AttitudeThrustSetpoint& setpoint, bool commanding,
                       const AutopilotReport& ll);

  MotorState state() const { return state_; }
  const LowLevelCommanderCounters& counters() const { return counters_; }

 private:
  void enter(MotorState s, hal::TimeNs now) {
    state_ = s;
    since_ = now;
  }

  LowLevelCommanderConfig cfg_;
  MotorState state_ = MotorState::off;
  MotorState after_neutral_ = MotorState::off;
  hal::TimeNs since_ = 0;
  bool reported_running_ = false;
  LowLevelCommanderCounters counters_;
};

}  // namespace control
