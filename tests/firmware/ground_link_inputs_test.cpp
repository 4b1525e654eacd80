// firmware/ground_link_inputs.hpp: the ground link sees the control loop's
// status and the published estimate, every field from where it is kept.
#include <string>

#include <catch2/catch.hpp>

#include "firmware/ground_link_inputs.hpp"

using firmware::FlightStatus;
using firmware::ground_link_inputs;

TEST_CASE("the ground link's inputs carry the flight's status, the battery, the published estimate and its sources' health") {
  FlightStatus st;
  st.phase = control::FlightPhase::to_waypoint;
  st.armed = true;
  st.latched = control::FailsafeAction::hold;
  st.latched_reasons = 0x5u;
  st.refusals = 3;
  st.refusal = {'n', 'o', ' ', 'm', 'i', 's', 's', 'i', 'o', 'n'};
  st.waypoint = 4;
  st.battery_v = 11.62;
  st.x = 99;  // the status's own copy of the position is not what the link reports
  estimation::fusion::FusedEstimate est;
  est.position_valid = true;
  est.position = {1.5, -2.25, 1.125};
  est.velocity = {0.25, -0.5, 0.0625};
  est.roll = 0.01;
  est.pitch = -0.02;
  est.yaw = 3.0;
  est.height_valid = true;
  est.imu_ok = true;
  est.position_sigma = 0.03;
  est.covariance(2, 2) = 0.0004;  // z: 2 cm
  auto& laser = est.sources[static_cast<std::size_t>(estimation::fusion::Source::laser)];
  laser.enabled = true;
  laser.active = false;
  laser.reason = estimation::fusion::OutReason::innovation;

  const firmware::GroundLinkInputs in = ground_link_inputs(st, est, 7 * hal::kNsPerS, 1'800'000'000'000'000'000);
  CHECK(in.now == 7 * hal::kNsPerS);
  CHECK(in.unix_ns == 1'800'000'000'000'000'000);
  CHECK(in.phase == control::FlightPhase::to_waypoint);
  CHECK(in.armed);
  CHECK(in.latched == control::FailsafeAction::hold);
  CHECK(in.latched_reasons == 0x5u);
  CHECK(in.refusals == 3);
  CHECK(std::string(in.refusal) == "no mission");
  CHECK(in.waypoint == 4);
  CHECK(in.battery_v == 11.62);
  CHECK(in.battery_remaining_pct == -1);  // no charge model: unknown, not a guess
  CHECK(in.position_valid);
  CHECK(in.x == 1.5);
  CHECK(in.y == -2.25);
  CHECK(in.z == 1.125);
  CHECK(in.vx == 0.25);
  CHECK(in.vy == -0.5);
  CHECK(in.vz == 0.0625);
  CHECK(in.roll == 0.01);
  CHECK(in.pitch == -0.02);
  CHECK(in.yaw == 3.0);
  CHECK(in.height_valid);
  CHECK(in.imu_ok);
  CHECK(in.position_sigma == 0.03);
  CHECK(in.height_sigma == Approx(0.02));
  const auto& l = in.sources[static_cast<std::size_t>(estimation::fusion::Source::laser)];
  CHECK(l.enabled);
  CHECK_FALSE(l.active);
  CHECK(l.reason == estimation::fusion::OutReason::innovation);
}

TEST_CASE("before the first battery sample the ground link reports the voltage unknown") {
  const FlightStatus st;  // as FlightControl publishes it until a sample comes
  const firmware::GroundLinkInputs in = ground_link_inputs(st, estimation::fusion::FusedEstimate{}, 0, 0);
  CHECK(in.battery_v == 0.0);
  CHECK_FALSE(in.position_valid);
}
