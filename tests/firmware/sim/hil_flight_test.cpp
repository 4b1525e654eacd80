// The flight image's topology flies in hardware-in-the-loop simulation: the
// real URG and AscTec drivers over their wire protocols, the camera through
// the V4L2 backend and the ground-camera odometer, the estimation loop, the
// control loop with the mission executive and the motor sequences, against
// the simulated world (hal/sim/world) on one lockstep schedule.
#include <catch2/catch.hpp>

#include "firmware/ground_link/ground_link.hpp"
#include "firmware/sim/hil_flight.hpp"
#include "tests/firmware/sim/hil_missions.hpp"

using firmware::sim::HilConfig;
using firmware::sim::HilResult;

namespace {
using hil_missions::short_hop;

void check_flew_and_landed(const HilResult& r) {
  INFO("start error '" << r.start_error << "', final phase " << control::to_string(r.final_phase) << ", "
                       << r.duration_s << " s, max height " << r.max_height << " m, waypoints "
                       << r.waypoints_reached);
  REQUIRE(r.start_error.empty());
  CHECK(r.max_height > 1.2);               // it took off and climbed
  CHECK(r.waypoints_reached == 1);         // flew to its waypoint
  CHECK(r.reached_end);                    // landed and disarmed by itself
  CHECK(r.landed);
  CHECK(r.wall_collisions == 0);
  CHECK(r.commander.starts == 1);          // the ARM7 confirmed the stick start
  CHECK(r.commander.stops == 1);           // and the stick stop
}
}  // namespace

TEST_CASE("hil: a short mission flies through the real drivers with the camera in the loop, and lands") {
  HilConfig cfg;
  cfg.seed = 3;
  const HilResult r = firmware::sim::fly_hil(short_hop(), cfg);
  check_flew_and_landed(r);
  CHECK(r.captures == 1);
  CHECK(r.frames_processed > 200);         // the odometer ran on the rendered frames
  CHECK(r.estimate_error_xy_rms < 0.10);   // the fused estimate it flew on
}

TEST_CASE("hil: same seed, same flight") {
  HilConfig cfg;
  cfg.seed = 5;
  cfg.camera = false;  // the determinism of the drivers' path; the camera's has its own test
  const HilResult a = firmware::sim::fly_hil(short_hop(), cfg);
  const HilResult b = firmware::sim::fly_hil(short_hop(), cfg);
  REQUIRE(a.samples.size() == b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    INFO("sample " << i);
    REQUIRE(a.samples[i].truth == b.samples[i].truth);
    REQUIRE(a.samples[i].estimate == b.samples[i].estimate);
  }
}

TEST_CASE("hil: with the ground link in the loop its heartbeats keep the base-link rule quiet and cut, it holds, then lands") {
  HilConfig cfg;
  cfg.seed = 4;
  cfg.camera = false;
  cfg.ground_link = true;
  SECTION("the link stays up: the ground station arms, takes off, holds, starts the mission, and it lands") {
    cfg.ground_commands = true;
    const HilResult r = firmware::sim::fly_hil(short_hop(), cfg);
    check_flew_and_landed(r);
    CHECK(r.latched == control::FailsafeAction::none);
    CHECK(r.gcs_heartbeats > 10);
    CHECK(r.link_losses == 0);
    // Each of the three commands acknowledged as accepted, once, in order.
    namespace mav = firmware::mav;
    std::vector<std::pair<int, int>> acks;
    for (const auto& a : r.gcs_acks) acks.emplace_back(a.command, a.result);
    const std::vector<std::pair<int, int>> want{{mav::kCmdComponentArmDisarm, mav::kResultAccepted},
                                                {mav::kCmdNavTakeoff, mav::kResultAccepted},
                                                {mav::kCmdMissionStart, mav::kResultAccepted}};
    CHECK(acks == want);
    // The phases: armed idle on the floor, the climb, the hold, then the mission.
    using P = control::FlightPhase;
    const std::vector<P> phases_want{P::arming, P::armed_idle, P::taking_off, P::holding, P::to_waypoint,
                                     P::at_waypoint, P::landing, P::disarmed};
    CHECK(r.phases == phases_want);
    // What the ground station saw: on the ground, taking off, in the air, landing, on the ground.
    const std::vector<std::uint8_t> landed_want{mav::kLandedOnGround, mav::kLandedTakeoff, mav::kLandedInAir,
                                                mav::kLandedLanding, mav::kLandedOnGround};
    CHECK(r.landed_states == landed_want);
  }
  SECTION("the link is cut in flight") {
    control::Mission m = short_hop();
    m.waypoints[0].hold_s = 60;  // still at the waypoint when the link goes
    cfg.ground_link_cut_s = 10;
    const HilResult r = firmware::sim::fly_hil(m, cfg);
    INFO("start error '" << r.start_error << "', final phase " << control::to_string(r.final_phase));
    REQUIRE(r.start_error.empty());
    CHECK(r.link_losses == 1);
    // The failsafe table: warn after 2 s, hold after 5 s, land (the hold's timeout or the 15 s rule).
    CHECK(r.first_failsafe == control::FailsafeAction::hold);
    CHECK(r.first_failsafe_reasons == control::kBaseLinkLost);
    // 5 s after the last heartbeat, which came up to 1 s before the cut.
    CHECK(r.first_failsafe_t > 14);
    CHECK(r.first_failsafe_t < 15.5);
    CHECK(r.latched >= control::FailsafeAction::hold);
    bool held = false;
    double hold_t = -1, land_t = -1;
    for (const auto& e : r.events) {
      if (e.kind != control::EventKind::phase_changed) continue;
      if (e.phase == control::FlightPhase::failsafe_hold && hold_t < 0) {
        held = true;
        hold_t = hal::to_seconds(e.t - r.start_ns);
      }
      if ((e.phase == control::FlightPhase::landing || e.phase == control::FlightPhase::failsafe_land) && land_t < 0) {
        land_t = hal::to_seconds(e.t - r.start_ns);
      }
    }
    CHECK(held);
    CHECK(hold_t == Approx(r.first_failsafe_t).margin(0.2));
    CHECK(land_t > hold_t);
    CHECK(r.reached_end);
    CHECK(r.landed);
    CHECK(r.wall_collisions == 0);
  }
}
