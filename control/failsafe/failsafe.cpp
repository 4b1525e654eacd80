#include "control/failsafe/failsafe.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace control {

std::string_view to_string(FailsafeAction a) {
  switch (a) {
    case FailsafeAction::none: return "none";
    case FailsafeAction::warn: return "warn";
    case FailsafeAction::hold: return "hold";
    case FailsafeAction::land_here: return "land-here";
    case FailsafeAction::descend_blind: return "descend-blind";
    case FailsafeAction::disarm: return "disarm";
  }
  return "?";
}

std::string_view describe_reasons(std::uint32_t mask, char* buf, std::size_t size) {
  static constexpr const char* kNames[] = {"position-lost", "position-degraded", "height-lost",  "autopilot-link-lost",
                                           "battery-low",   "battery-critical",  "geofence-ahead", "geofence-outside",
                                           "base-link-lost", "crash-tilt", "motors-did-not-start"};
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::size(kNames); ++i) {
    if ((mask & (1u << i)) == 0) continue;
    const std::size_t len = std::strlen(kNames[i]);
    const std::size_t need = len + (n ? 1 : 0);
    if (n + need >= size) break;
    if (n) buf[n++] = ',';
    std::memcpy(buf + n, kNames[i], len);
    n += len;
  }
  if (size) buf[std::min(n, size - 1)] = '\0';
  return {buf, n};
}

bool Geofence::contains(const Eigen::Vector3d& p, double extra_margin) const {
  const double m = margin + extra_margin;
  // The floor is no fence: the vehicle sits and lands on it.
  return p.x() >= min.x() + m && p.x() <= max.x() - m && p.y() >= min.y() + m && p.y() <= max.y() - m &&
         p.z() <= max.z() - m;
}

namespace {
void raise(FailsafeDecision& d, FailsafeAction a, std::uint32_t reason) {
  d.reasons |= reason;
  if (a > d.action) d.action = a;
}
double age_s(hal::TimeNs now, hal::TimeNs then) { return hal::to_seconds(now - then); }
}  // namespace

FailsafeDecision evaluate_failsafe(const FailsafeInput& in, const FailsafeConfig& cfg) {
  FailsafeDecision d;
  const msg::VehicleEstimate& e = in.estimate;

  const bool position_lost = !e.position_valid || age_s(in.now, e.stamp) > cfg.estimate_timeout_s;
  const bool height_lost = !e.height_valid || age_s(in.now, in.last_height_ns) > cfg.height_timeout_s;
  if (position_lost) {
    raise(d, FailsafeAction::descend_blind, kPositionLost);
  } else if (e.position_sigma > cfg.degraded_sigma) {
    raise(d, FailsafeAction::land_here, kPositionDegraded);
  }
  if (height_lost) raise(d, FailsafeAction::land_here, kHeightLost);

  if (age_s(in.now, in.last_autopilot_ns) > cfg.autopilot_timeout_s) {
    raise(d, FailsafeAction::disarm, kAutopilotLinkLost);
  }

  if (in.battery_voltage < cfg.battery_critical_v) {
    raise(d, FailsafeAction::land_here, kBatteryCritical | kBatteryLow);
  } else if (in.battery_voltage < cfg.battery_low_v) {
    raise(d, FailsafeAction::warn, kBatteryLow);
  }

  if (!position_lost) {
    if (!cfg.fence.contains(e.position, -0.5 * cfg.fence.margin)) {
      raise(d, FailsafeAction::land_here, kGeofenceOutside);
    } else {
      // Where the vehicle would stop if it started braking after the latency.
      const Eigen::Vector3d& v = e.velocity;
      const Eigen::Vector3d stop =
          e.position + v * cfg.geofence_latency_s + v * (v.norm() / (2 * cfg.geofence_brake_accel));
      if (!cfg.fence.contains(stop)) raise(d, FailsafeAction::hold, kGeofenceAhead);
    }
  }

  const double base_age = age_s(in.now, in.last_base_ns);
  if (base_age > cfg.base_link_land_s) {
    raise(d, FailsafeAction::land_here, kBaseLinkLost);
  } else if (base_age > cfg.base_link_hold_s) {
    raise(d, FailsafeAction::hold, kBaseLinkLost);
  } else if (base_age > cfg.base_link_warn_s) {
    raise(d, FailsafeAction::warn, kBaseLinkLost);
  }

  if (std::cos(e.roll) * std::cos(e.pitch) < std::cos(cfg.crash_tilt)) {
    raise(d, FailsafeAction::disarm, kCrashTilt);
  }

  if (!in.flying && d.action > FailsafeAction::warn) d.action = FailsafeAction::warn;
  return d;
}

}  // namespace control
