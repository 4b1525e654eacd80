// What the flight image does when the autopilot's serial link stops in
// flight (hardware in the loop: the real AscTec driver on the simulated
// cable, pulled out of the simulated ARM7): the failsafe table's rule
// "autopilot link lost -> Disarm" stops our commanding, and the ARM7's own
// failsafe (no CTRL_INPUT for its timeout: level, descend on its own height
// sensor, motors off on the floor) brings the vehicle down.
#include <catch2/catch.hpp>

#include <algorithm>

#include "control/failsafe/failsafe.hpp"
#include "firmware/sim/hil_flight.hpp"

namespace {
control::Mission hop_with_a_long_hold() {
  control::Mission m;
  m.takeoff_height = 1.5;
  m.speed = 0.8;
  m.waypoints = {{3.0, 2.0, 1.5, 0.0, 20.0, false}};
  return m;
}
}  // namespace

TEST_CASE("hil: the autopilot's cable pulled in flight: the image disarms and the ARM7's own failsafe lands") {
  firmware::sim::HilConfig cfg;
  cfg.seed = 4;
  cfg.camera = false;
  // 3 s on the floor, then the take-off; at 12 s it holds at 1.5 m.
  cfg.faults.push_back({hal::sim::world::FaultKind::autopilot_unplugged, 12.0, 0.0});
  const firmware::sim::HilResult r = firmware::sim::fly_hil(hop_with_a_long_hold(), cfg);
  INFO("start error '" << r.start_error << "', final phase " << control::to_string(r.final_phase) << ", "
                       << r.duration_s << " s, max height " << r.max_height << " m");
  REQUIRE(r.start_error.empty());
  CHECK(r.max_height > 1.2);  // it was flying when the cable came out
  const auto failsafe = std::find_if(r.events.begin(), r.events.end(), [](const control::MissionEvent& e) {
    return e.kind == control::EventKind::failsafe && (e.reasons & control::kAutopilotLinkLost) != 0;
  });
  REQUIRE(failsafe != r.events.end());
  CHECK(failsafe->action == control::FailsafeAction::disarm);
  CHECK(hal::to_seconds(failsafe->t) > 12.0);
  CHECK(hal::to_seconds(failsafe->t) < 13.5);  // noticed within the autopilot timeout and a poll
  CHECK(r.final_phase == control::FlightPhase::disarmed);
  CHECK(r.landed);  // on the floor, motors off: the ARM7 did it on its own
  CHECK(r.wall_collisions == 0);
  CHECK(r.commander.stops == 0);  // no stick stop could reach it
  CHECK(r.waypoints_reached <= 1);
}
