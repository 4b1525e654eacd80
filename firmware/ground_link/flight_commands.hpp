#pragma once
// The base-station commands onto FlightControl's requests: the same calls
// the image's --start, SIGUSR2 (start) and SIGUSR1 (resume) make.
//   mission start -> Start (arm and fly the loaded mission; the preflight may refuse it)
//   land          -> Land
//   disarm        -> Land (land where it is, or disarm on the floor: the ground
//                    never cuts the motors in the air)
//   continue      -> Resume (after a pause, or after the safety pilot handed back)
//   pause         -> Hold (brake and hold where it is until continue)
//   arm, take-off: FlightControl has no such request (arming alone and a
//                    take-off are parts of Start, which flies the loaded
//                    mission): MAV_RESULT_UNSUPPORTED, and a STATUSTEXT says so.
// A refusal arrives later in FlightStatus (refused/refusal/refusals), which
// GroundLink turns into a STATUSTEXT.
// The mission: an upload goes through FlightControl::offer_mission (adopted
// by the control loop without allocating, refused while armed), a
// MISSION_SET_CURRENT through request_waypoint.
#include "firmware/flight_control.hpp"
#include "firmware/ground_link/ground_link.hpp"

namespace firmware {

constexpr FlightRequest flight_request_for(GroundCommand c) noexcept {
  switch (c) {
    case GroundCommand::MissionStart: return FlightRequest::Start;
    case GroundCommand::Land:
    case GroundCommand::Disarm: return FlightRequest::Land;
    case GroundCommand::Resume: return FlightRequest::Resume;
    case GroundCommand::Hold: return FlightRequest::Hold;
    case GroundCommand::Arm:
    case GroundCommand::TakeOff: return FlightRequest::None;
  }
  return FlightRequest::None;
}

class FlightControlCommands final : public CommandSink {
 public:
  explicit FlightControlCommands(FlightControl& flight) noexcept : flight_(flight) {}
  CommandOutcome submit(GroundCommand c) noexcept override {
    const FlightRequest r = flight_request_for(c);
    if (r == FlightRequest::None) return CommandOutcome::kUnsupported;
    flight_.request(r);
    return CommandOutcome::kAccepted;
  }
  control::MissionLimits mission_limits() const noexcept override { return flight_.mission_limits(); }
  bool offer_mission(const control::Mission* m) noexcept override { return flight_.offer_mission(m); }
  HandoverState handover() noexcept override {
    switch (flight_.mission_handover()) {
      case MissionHandover::kAccepted: return HandoverState::kAccepted;
      case MissionHandover::kRefused:
      case MissionHandover::kIdle: return HandoverState::kRefused;  // idle: nothing was offered
      case MissionHandover::kOffered: break;
    }
    return HandoverState::kPending;
  }
  void set_current_waypoint(int waypoint) noexcept override { flight_.request_waypoint(waypoint); }

 private:
  FlightControl& flight_;
};

}  // namespace firmware
