#pragma once
// What the ground link is told about the vehicle each cycle, taken from the
// control loop's status and the published estimate, and the captures it
// reports: stated once, for the
// flight image (onboard_main.cpp) and the hardware-in-the-loop flight
// (sim/hil_flight.cpp). It lives beside both rather than in ground_link/, so
// that the link's library does not depend on the control loop's.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "estimation/fusion/fusion_types.hpp"
#include "firmware/flight_control.hpp"
#include "firmware/ground_link/ground_link.hpp"
#include "payload/catalog/capture.hpp"
#include "hal/time.hpp"

namespace firmware {

// `unix_ns`: the wall clock for the signing timestamps (0: unknown). The
// strings and numbers are copied, except `refusal`, which points into `st`:
// the inputs are valid while `st` is.
inline GroundLinkInputs ground_link_inputs(const FlightStatus& st, const estimation::fusion::FusedEstimate& est,
                                           hal::TimeNs now, std::int64_t unix_ns) noexcept {
  GroundLinkInputs in;
  in.now = now;
  in.unix_ns = unix_ns;
  in.phase = st.phase;
  in.armed = st.armed;
  in.latched = st.latched;
  in.latched_reasons = st.latched_reasons;
  in.refusals = st.refusals;
  in.refusal = st.refusal.data();
  in.waypoint = st.waypoint;
  in.battery_v = st.battery_v;
  in.position_valid = est.position_valid;
  in.x = est.position.x();
  in.y = est.position.y();
  in.z = est.position.z();
  in.vx = est.velocity.x();
  in.vy = est.velocity.y();
  in.vz = est.velocity.z();
  in.roll = est.roll;
  in.pitch = est.pitch;
  in.yaw = est.yaw;
  in.height_valid = est.height_valid;
  in.imu_ok = est.imu_ok;
  in.position_sigma = est.position_sigma;
  in.height_sigma = est.covariance(2, 2) > 0 ? std::sqrt(est.covariance(2, 2)) : 0.0;
  for (std::size_t i = 0; i < in.sources.size(); ++i) {
    in.sources[i].enabled = est.sources[i].enabled;
    in.sources[i].active = est.sources[i].active;
    in.sources[i].reason = est.sources[i].reason;
  }
  return in;
}

// A capture the catalog stored (CaptureLink::pop_stored), as the link reports it.
inline CapturedImage captured_image(const payload::catalog::StoredCapture& s) noexcept {
  CapturedImage c;
  c.id = s.id;
  c.t = s.record.t;
  c.wall_ns = s.record.wall_ns;
  c.x = s.record.position.x();
  c.y = s.record.position.y();
  c.z = s.record.position.z();
  c.roll = s.record.roll;
  c.pitch = s.record.pitch;
  c.yaw = s.record.yaw;
  c.position_valid = s.record.position_valid;
  return c;
}

}  // namespace firmware
