// The motor start/stop sequences the ARM7 expects, and the pilot's switch.
#include <catch2/catch.hpp>

#include "control/position/low_level_commander.hpp"

using namespace control;
using Kind = LowLevelCommand::Kind;

namespace {
constexpr hal::TimeNs kPeriod = 5 * hal::kNsPerMs;

msg::AttitudeThrustSetpoint flying(double thrust = 0.5) {
  msg::AttitudeThrustSetpoint sp;
  sp.motors_on = true;
  sp.thrust = thrust;
  sp.roll = 0.1;
  return sp;
}

struct Bench {
  LowLevelCommander cmd;
  AutopilotReport ll{true, true, false};
  hal::TimeNs now = 0;
  LowLevelCommand step(const msg::AttitudeThrustSetpoint& sp, bool commanding = true) {
    now += kPeriod;
    return cmd.step(now, sp, commanding, ll);
  }
};
}  // namespace

TEST_CASE("commander: motors off and nothing wanted sends nothing") {
  Bench b;
  CHECK(b.step(msg::AttitudeThrustSetpoint{}).kind == Kind::none);
  CHECK(b.cmd.state() == MotorState::off);
}

TEST_CASE("commander: a start holds the start stick until the ARM7 reports its motors, then neutral, then the setpoint") {
  Bench b;
  for (int i = 0; i < 40; ++i) REQUIRE(b.step(flying()).kind == Kind::start_stick);
  CHECK(b.cmd.state() == MotorState::starting);
  b.ll.motors_running = true;
  // Neutral for neutral_s (0.2 s = 40 cycles), then the setpoint itself.
  int neutral = 0;
  LowLevelCommand c;
  while ((c = b.step(flying(0.3))).kind == Kind::neutral) ++neutral;
  CHECK(neutral >= 39);
  CHECK(neutral <= 41);  // 0.2 s at 5 ms, whichever way the last cycle rounds
  CHECK(c.kind == Kind::setpoint);
  CHECK(c.setpoint.thrust == Approx(0.3));
  CHECK(b.cmd.state() == MotorState::running);
  CHECK(b.cmd.counters().starts == 1);
}

TEST_CASE("commander: motors off wanted while running sends the stop stick until the ARM7 reports them off") {
  Bench b;
  b.ll.motors_running = true;
  CHECK(b.step(flying()).kind == Kind::setpoint);  // already running: straight to the setpoint
  for (int i = 0; i < 30; ++i) REQUIRE(b.step(msg::AttitudeThrustSetpoint{}).kind == Kind::stop_stick);
  b.ll.motors_running = false;
  int neutral = 0;
  LowLevelCommand c;
  while ((c = b.step(msg::AttitudeThrustSetpoint{})).kind == Kind::neutral) ++neutral;
  CHECK(neutral >= 39);
  CHECK(neutral <= 41);  // 0.2 s at 5 ms, whichever way the last cycle rounds
  CHECK(c.kind == Kind::none);
  CHECK(b.cmd.state() == MotorState::off);
  CHECK(b.cmd.counters().stops == 1);
}

TEST_CASE("commander: a start never confirmed gives up after start_timeout_s and sends nothing more") {
  Bench b;
  int sticks = 0;
  LowLevelCommand c;
  while ((c = b.step(flying())).kind == Kind::start_stick) ++sticks;
  CHECK(sticks == Approx(3.0 / 0.005).margin(2));
  CHECK(b.cmd.state() == MotorState::start_failed);
  CHECK(b.cmd.counters().start_failures == 1);
  for (int i = 0; i < 10; ++i) CHECK(b.step(flying()).kind == Kind::none);
  // Once the setpoint stops asking, a new start may begin.
  CHECK(b.step(msg::AttitudeThrustSetpoint{}).kind == Kind::none);
  CHECK(b.step(flying()).kind == Kind::start_stick);
}

TEST_CASE("commander: with the pilot's switch off nothing is sent, and the flight goes on from what the ARM7 reports") {
  Bench b;
  b.ll.motors_running = true;
  CHECK(b.step(flying()).kind == Kind::setpoint);
  b.ll.serial_enabled = false;
  for (int i = 0; i < 20; ++i) CHECK(b.step(flying()).kind == Kind::none);
  CHECK(b.cmd.counters().withheld_cycles == 20);
  b.ll.serial_enabled = true;
  // Motors still running: the setpoint again, no start sequence in the air.
  CHECK(b.step(flying()).kind == Kind::setpoint);
  CHECK(b.cmd.counters().starts == 0);
}

TEST_CASE("commander: an executive that lets the pilot fly is not commanded even with the switch on") {
  Bench b;
  b.ll.motors_running = true;
  CHECK(b.step(flying(), false).kind == Kind::none);
  CHECK(b.cmd.counters().withheld_cycles == 0);  // withheld by the executive, not by the switch
}

TEST_CASE("commander: motors that stop under a running flight are counted and not restarted behind the pilot's back") {
  Bench b;
  b.ll.motors_running = true;
  CHECK(b.step(flying()).kind == Kind::setpoint);
  b.ll.motors_running = false;
  CHECK(b.step(flying()).kind == Kind::setpoint);
  CHECK(b.cmd.counters().stopped_under_us == 1);
  CHECK(b.cmd.state() == MotorState::running);
}
