#pragma once
// The failsafe: a pure function of (time, state, flags) that says what the
// vehicle must do. Each rule maps one condition to an action; the actions are
// ordered by severity and the most severe one wins. The mission executive
// latches the result (an action never de-escalates during a flight, except a
// blind descent whose position has come back: it becomes a controlled
// landing where the vehicle is, control/mission/mission_executive.hpp).
//
// Rules (thresholds in FailsafeConfig):
//   position estimate lost (invalid or stale)  -> DescendBlind
//   position estimate degraded (sigma large)   -> LandHere
//   height lost (laser invalid or stale)       -> LandHere (the position estimate's z still works)
//   position and height both lost              -> DescendBlind
//   autopilot link lost (no status/ack)        -> Disarm (nothing we send arrives; the
//                                                 ARM7's own emergency landing takes over)
//   battery low                                -> Warn
//   battery critical                           -> LandHere
//   geofence about to be crossed (stopping
//     point outside the hold minus a margin)   -> Hold
//   outside the geofence already               -> LandHere
//   base-station link lost                     -> Warn, after base_link_hold_s Hold,
//                                                 after base_link_land_s LandHere
//   attitude beyond crash_tilt                 -> Disarm
// On the ground (not flying) the rules only warn: the preflight check refuses
// to arm instead.
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "hal/msg/estimate.hpp"
#include "hal/time.hpp"

namespace control {

enum class FailsafeAction : std::uint8_t { none = 0, warn = 1, hold = 2, land_here = 3, descend_blind = 4, disarm = 5 };

std::string_view to_string(FailsafeAction a);

// One bit per rule, so a decision says every reason that applies.
enum FailsafeReason : std::uint32_t {
  kReasonNone = 0,
  kPositionLost = 1u << 0,
  kPositionDegraded = 1u << 1,
  kHeightLost = 1u << 2,
  kAutopilotLinkLost = 1u << 3,
  kBatteryLow = 1u << 4,
  kBatteryCritical = 1u << 5,
  kGeofenceAhead = 1u << 6,
  kGeofenceOutside = 1u << 7,
  kBaseLinkLost = 1u << 8,
  kCrashTilt = 1u << 9,
  // Not a rule of evaluate_failsafe: the executive's own abort when the
  // autopilot never reports its motors running after a start.
  kMotorsDidNotStart = 1u << 10,
};

// Names the reasons set in mask, e.g. "position-lost,battery-low"; writes into
// buf (no allocation) and returns the view of what was written.
std::string_view describe_reasons(std::uint32_t mask, char* buf, std::size_t size);

struct Geofence {
  Eigen::Vector3d min = Eigen::Vector3d(0, 0, 0);
  Eigen::Vector3d max = Eigen::Vector3d(20, 15, 12);
  double margin = 0.8;  // [m] kept from every wall and the ceiling (not the floor)
  bool contains(const Eigen::Vector3d& p, double extra_margin = 0) const;
};

struct FailsafeConfig {
  double estimate_timeout_s = 0.3;       // position estimate older than this is lost
  double height_timeout_s = 0.5;
  double degraded_sigma = 0.5;           // [m]
  double autopilot_timeout_s = 0.5;
  double battery_low_v = 10.8;           // loaded voltage, 3S LiPo
  double battery_critical_v = 10.4;
  double base_link_warn_s = 2.0;
  double base_link_hold_s = 5.0;
  double base_link_land_s = 15.0;
  double geofence_brake_accel = 1.0;     // [m/s^2] assumed braking capacity
  double geofence_latency_s = 0.2;       // reaction time before braking starts
  double crash_tilt = 1.0;               // [rad]
  Geofence fence;
};

// Everything the decision looks at. Times are int64 ns on the loop's clock.
struct FailsafeInput {
  hal::TimeNs now = 0;
  bool flying = false;                     // airborne (after take-off, before touchdown)
  msg::VehicleEstimate estimate;                // latest estimate (stamp = measurement time)
  hal::TimeNs last_height_ns = 0;          // last valid laser height
  hal::TimeNs last_autopilot_ns = 0;       // last status/ack from the ARM7
  hal::TimeNs last_base_ns = 0;            // last heartbeat from the base station
  double battery_voltage = 12.0;           // [V], as reported by the autopilot
};

struct FailsafeDecision {
  FailsafeAction action = FailsafeAction::none;
  std::uint32_t reasons = kReasonNone;
};

FailsafeDecision evaluate_failsafe(const FailsafeInput& in, const FailsafeConfig& cfg);

}  // namespace control
