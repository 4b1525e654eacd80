// One test per failsafe rule: the healthy input decides nothing, and changing
// exactly one condition gives that rule's action and reason.
#include <catch2/catch.hpp>
#include <cstring>

#include "control/failsafe/failsafe.hpp"

using namespace control;
using Eigen::Vector3d;

namespace {
constexpr hal::TimeNs kNow = 100 * hal::kNsPerS;

FailsafeInput healthy() {
  FailsafeInput in;
  in.now = kNow;
  in.flying = true;
  in.estimate.stamp = kNow - 5 * hal::kNsPerMs;
  in.estimate.position = Vector3d(10, 7, 3);
  in.estimate.position_valid = true;
  in.estimate.position_sigma = 0.05;
  in.estimate.height = 3;
  in.estimate.height_valid = true;
  in.last_height_ns = kNow - 20 * hal::kNsPerMs;
  in.last_autopilot_ns = kNow - 10 * hal::kNsPerMs;
  in.last_base_ns = kNow - 500 * hal::kNsPerMs;
  in.battery_voltage = 11.6;
  return in;
}
const FailsafeConfig kCfg{};
}  // namespace

TEST_CASE("failsafe: a healthy vehicle gets no action") {
  const FailsafeDecision d = evaluate_failsafe(healthy(), kCfg);
  CHECK(d.action == FailsafeAction::none);
  CHECK(d.reasons == kReasonNone);
}

TEST_CASE("failsafe: actions are ordered by severity") {
  CHECK(FailsafeAction::warn < FailsafeAction::hold);
  CHECK(FailsafeAction::hold < FailsafeAction::land_here);
  CHECK(FailsafeAction::land_here < FailsafeAction::descend_blind);
  CHECK(FailsafeAction::descend_blind < FailsafeAction::disarm);
}

TEST_CASE("failsafe: position estimate invalid -> descend blind") {
  FailsafeInput in = healthy();
  in.estimate.position_valid = false;
  const auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::descend_blind);
  CHECK(d.reasons == kPositionLost);
}

TEST_CASE("failsafe: position estimate stale -> descend blind, fresh just inside the timeout -> none") {
  FailsafeInput in = healthy();
  in.estimate.stamp = kNow - hal::from_seconds(kCfg.estimate_timeout_s) - 1;
  CHECK(evaluate_failsafe(in, kCfg).action == FailsafeAction::descend_blind);
  in.estimate.stamp = kNow - hal::from_seconds(kCfg.estimate_timeout_s) + hal::kNsPerMs;
  CHECK(evaluate_failsafe(in, kCfg).action == FailsafeAction::none);
}

TEST_CASE("failsafe: position estimate degraded -> land here") {
  FailsafeInput in = healthy();
  in.estimate.position_sigma = kCfg.degraded_sigma * 1.5;
  const auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::land_here);
  CHECK(d.reasons == kPositionDegraded);
}

TEST_CASE("failsafe: laser height lost (invalid or stale) -> land here") {
  FailsafeInput in = healthy();
  in.estimate.height_valid = false;
  auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::land_here);
  CHECK(d.reasons == kHeightLost);
  in = healthy();
  in.last_height_ns = kNow - hal::from_seconds(kCfg.height_timeout_s + 0.1);
  CHECK(evaluate_failsafe(in, kCfg).reasons == kHeightLost);
}

TEST_CASE("failsafe: position and height both lost -> descend blind with both reasons") {
  FailsafeInput in = healthy();
  in.estimate.position_valid = false;
  in.estimate.height_valid = false;
  const auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::descend_blind);
  CHECK(d.reasons == (kPositionLost | kHeightLost));
}

TEST_CASE("failsafe: autopilot link silent -> disarm") {
  FailsafeInput in = healthy();
  in.last_autopilot_ns = kNow - hal::from_seconds(kCfg.autopilot_timeout_s + 0.05);
  const auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::disarm);
  CHECK(d.reasons == kAutopilotLinkLost);
}

TEST_CASE("failsafe: battery low -> warn, critical -> land here") {
  FailsafeInput in = healthy();
  in.battery_voltage = (kCfg.battery_low_v + kCfg.battery_critical_v) / 2;
  auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::warn);
  CHECK(d.reasons == kBatteryLow);
  in.battery_voltage = kCfg.battery_critical_v - 0.1;
  d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::land_here);
  CHECK((d.reasons & kBatteryCritical) != 0);
}

TEST_CASE("failsafe: flying toward a wall so that the stopping point leaves the fence -> hold") {
  FailsafeInput in = healthy();
  // 1.5 m from the x-max wall (inside the 0.8 m margin by 0.7 m), 1.5 m/s toward it:
  // stop = 0.45 m latency + 1.125 m braking > 0.7 m.
  in.estimate.position = Vector3d(kCfg.fence.max.x() - 1.5, 7, 3);
  in.estimate.velocity = Vector3d(1.5, 0, 0);
  auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::hold);
  CHECK(d.reasons == kGeofenceAhead);
  // The same speed away from the wall is fine.
  in.estimate.velocity = Vector3d(-1.5, 0, 0);
  CHECK(evaluate_failsafe(in, kCfg).action == FailsafeAction::none);
  // Toward the ceiling too.
  in = healthy();
  in.estimate.position = Vector3d(10, 7, kCfg.fence.max.z() - 1.0);
  in.estimate.velocity = Vector3d(0, 0, 1.0);
  CHECK(evaluate_failsafe(in, kCfg).reasons == kGeofenceAhead);
}

TEST_CASE("failsafe: already past the fence (half the margin) -> land here, the floor is no fence") {
  FailsafeInput in = healthy();
  in.estimate.position = Vector3d(0.3, 7, 3);
  auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::land_here);
  CHECK((d.reasons & kGeofenceOutside) != 0);
  in = healthy();
  in.estimate.position = Vector3d(10, 7, -0.02);  // noise below the floor
  CHECK(evaluate_failsafe(in, kCfg).action == FailsafeAction::none);
}

TEST_CASE("failsafe: base-station link lost -> warn, then hold, then land here") {
  FailsafeInput in = healthy();
  in.last_base_ns = kNow - hal::from_seconds(kCfg.base_link_warn_s + 0.5);
  CHECK(evaluate_failsafe(in, kCfg).action == FailsafeAction::warn);
  in.last_base_ns = kNow - hal::from_seconds(kCfg.base_link_hold_s + 0.5);
  CHECK(evaluate_failsafe(in, kCfg).action == FailsafeAction::hold);
  in.last_base_ns = kNow - hal::from_seconds(kCfg.base_link_land_s + 0.5);
  const auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::land_here);
  CHECK(d.reasons == kBaseLinkLost);
}

TEST_CASE("failsafe: tilted beyond the crash angle -> disarm") {
  FailsafeInput in = healthy();
  in.estimate.roll = kCfg.crash_tilt + 0.1;
  const auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::disarm);
  CHECK(d.reasons == kCrashTilt);
}

TEST_CASE("failsafe: the most severe of several rules wins and every reason is reported") {
  FailsafeInput in = healthy();
  in.battery_voltage = kCfg.battery_low_v - 0.1;  // warn
  in.estimate.position_sigma = 1.0;               // land here
  in.last_autopilot_ns = 0;                       // disarm
  const auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::disarm);
  CHECK(d.reasons == (kBatteryLow | kPositionDegraded | kAutopilotLinkLost));
  char buf[128];
  CHECK(describe_reasons(d.reasons, buf, sizeof buf) == "position-degraded,autopilot-link-lost,battery-low");
}

TEST_CASE("failsafe: on the ground every rule only warns") {
  FailsafeInput in = healthy();
  in.flying = false;
  in.estimate.position_valid = false;
  const auto d = evaluate_failsafe(in, kCfg);
  CHECK(d.action == FailsafeAction::warn);
  CHECK(d.reasons == kPositionLost);
}

TEST_CASE("failsafe: describe_reasons never overruns its buffer") {
  char small[12];  // "position-lost" does not fit: nothing partial is written
  const auto s = describe_reasons(kPositionLost | kHeightLost, small, sizeof small);
  CHECK(s.empty());
  CHECK(std::strlen(small) == 0);
  char big[32];
  CHECK(describe_reasons(kPositionLost | kHeightLost, big, sizeof big) == "position-lost,height-lost");
}
