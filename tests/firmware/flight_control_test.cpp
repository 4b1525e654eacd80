// FlightControl's requests and their answers by ticket, without an
// autopilot (the AscTec link is never started): what the ground link's
// COMMAND_ACK is built from. The flights themselves (a live link) are in
// tests/firmware/sim (hil_flight_test.cpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "firmware/flight_control.hpp"
#include "firmware/ground_link/flight_commands.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

using namespace firmware;
using Catch::Matchers::Contains;

namespace {
struct Bench {
  hal::VirtualClock clock;
  hal::sim::SerialLink serial{clock, "/dev/ttyS0"};
  drivers::asctec::AsctecLink link{serial.host(), clock, drivers::asctec::AsctecLinkConfig{}, drivers::asctec::AsctecSinks{}};
  hal::TripleBuffer<msg::VehicleEstimate> estimate{msg::VehicleEstimate{}};
  FlightControl flight{control::ExecutiveConfig{}, control::LowLevelCommanderConfig{},
                       FlightControlSources{&estimate, nullptr, nullptr}, link, drivers::asctec::CommandScale{}};
  hal::TimeNs now = 10 * hal::kNsPerS;
  Bench() {
    msg::VehicleEstimate e;
    e.position = Eigen::Vector3d(2, 2, 0);
    e.position_valid = true;
    e.height_valid = true;
    estimate.write(e);
  }
  void step() {
    now += 5 * hal::kNsPerMs;
    flight.step(hal::Tick{0, now, now});
  }
};
}  // namespace

TEST_CASE("flight control answers each request by its ticket: an arm without the autopilot fails its preflight") {
  Bench b;
  CHECK(b.flight.answer().ticket == 0);  // nothing answered yet
  const std::uint32_t t = b.flight.request(FlightRequest::arm);
  CHECK(b.flight.answer().ticket != t);  // not before the loop took it
  b.step();
  const RequestAnswer a = b.flight.answer();
  CHECK(a.ticket == t);
  CHECK_FALSE(a.ok);
  CHECK(a.why == control::Refusal::preflight);
  const FlightStatus& st = b.flight.status();
  CHECK(st.refused == FlightRequest::arm);
  CHECK_THAT(std::string(st.refusal.data()), Contains("preflight"));
  CHECK(st.phase == control::FlightPhase::idle);
}

TEST_CASE("flight control refuses a take-off and a disarm while not armed as not now") {
  Bench b;
  const std::uint32_t t1 = b.flight.request_takeoff(1.5);
  b.step();
  CHECK(b.flight.answer().ticket == t1);
  CHECK(b.flight.answer().why == control::Refusal::not_now);
  CHECK_THAT(std::string(b.flight.status().refusal.data()), Contains("arm first"));
  const std::uint32_t t2 = b.flight.request(FlightRequest::force_disarm);
  b.step();
  CHECK(b.flight.answer().ticket == t2);
  CHECK_FALSE(b.flight.answer().ok);
  CHECK(b.flight.answer().why == control::Refusal::not_now);
}

TEST_CASE("flight control refuses an arm while a required device is down, naming it") {
  Bench b;
  b.flight.set_device_names({"urg", "camera"});
  b.flight.set_missing_devices(0b10);
  const std::uint32_t t = b.flight.request(FlightRequest::arm);
  b.step();
  CHECK(b.flight.answer().ticket == t);
  CHECK(b.flight.answer().why == control::Refusal::preflight);
  CHECK(std::string(b.flight.status().refusal.data()) == "preflight: required device down: camera");
}

TEST_CASE("the ground link's commands wait for the flight's answer and read a replaced request as superseded") {
  Bench b;
  FlightControlCommands commands(b.flight);
  REQUIRE(commands.submit(GroundCommand::arm, CommandArgs{}) == CommandOutcome::pending);
  CHECK(commands.poll().outcome == CommandOutcome::pending);
  b.step();
  CommandAnswer a = commands.poll();
  CHECK(a.outcome == CommandOutcome::refused);
  CHECK(a.why == CommandDenial::preflight);
  // Two before the loop runs: the first is replaced, never taken.
  REQUIRE(commands.submit(GroundCommand::take_off, CommandArgs{}) == CommandOutcome::pending);
  b.flight.request(FlightRequest::land);
  b.step();
  a = commands.poll();
  CHECK(a.outcome == CommandOutcome::refused);
  CHECK(a.why == CommandDenial::other);
  CHECK(b.flight.status().refused == FlightRequest::land);  // the one taken
}
