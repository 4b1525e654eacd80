#pragma once
// The base-station commands onto FlightControl's requests: the same calls
// the image's --start, SIGUSR2 (start) and SIGUSR1 (resume) make.
//   arm           -> Arm (arm and idle on the floor; the preflight may refuse it)
//   take-off      -> TakeOff (from the armed idle, to param7's height, then hold)
//   mission start -> Start (from the floor: arm and fly the loaded mission; from
//                    the armed idle or the take-off hold: fly it from there)
//   land          -> Land
//   disarm        -> Disarm (on the floor; refused in the air), ForceDisarm with
//                    param2 = 21196 (the motors stop, also in the air)
//   continue      -> Resume (after a pause, or after the safety pilot handed back)
//   pause         -> Hold (brake and hold where it is until continue)
// Each request is answered by the control loop (FlightControl::answer(), by
// ticket): submit() says kPending, poll() the answer, which GroundLink turns
// into the COMMAND_ACK (ACCEPTED, or TEMPORARILY_REJECTED / DENIED with the
// reason in result_param2); the text of a refusal arrives in FlightStatus
// (refusal/refusals), which GroundLink turns into a STATUSTEXT.
// The mission: an upload goes through FlightControl::offer_mission (adopted
// by the control loop without allocating, refused while armed), a
// MISSION_SET_CURRENT through request_waypoint (a command still waiting for
// its answer then reads as superseded: kOther).
#include "firmware/flight_control.hpp"
#include "firmware/ground_link/ground_link.hpp"

namespace firmware {

constexpr FlightRequest flight_request_for(GroundCommand c, bool force = false) noexcept {
  switch (c) {
    case GroundCommand::mission_start: return FlightRequest::start;
    case GroundCommand::land: return FlightRequest::land;
    case GroundCommand::disarm: return force ? FlightRequest::force_disarm : FlightRequest::disarm;
    case GroundCommand::resume: return FlightRequest::resume;
    case GroundCommand::hold: return FlightRequest::hold;
    case GroundCommand::arm: return FlightRequest::arm;
    case GroundCommand::take_off: return FlightRequest::take_off;
  }
  return FlightRequest::none;
}

constexpr CommandDenial denial_for(control::Refusal r) noexcept {
  switch (r) {
    case control::Refusal::preflight: return CommandDenial::preflight;
    case control::Refusal::not_now: return CommandDenial::not_now;
    case control::Refusal::invalid: return CommandDenial::invalid;
    case control::Refusal::in_air: return CommandDenial::in_air;
    case control::Refusal::none: break;
  }
  return CommandDenial::other;
}

class FlightControlCommands final : public CommandSink {
 public:
  explicit FlightControlCommands(FlightControl& flight) noexcept : flight_(flight) {}
  CommandOutcome submit(GroundCommand c, const CommandArgs& args) noexcept override {
    const FlightRequest r = flight_request_for(c, args.force);
    if (r == FlightRequest::none) return CommandOutcome::unsupported;
    ticket_ = r == FlightRequest::take_off ? flight_.request_takeoff(args.takeoff_height) : flight_.request(r);
    return CommandOutcome::pending;
  }
  CommandAnswer poll() noexcept override {
    const RequestAnswer a = flight_.answer();
    const auto ahead = static_cast<std::int32_t>(a.ticket - ticket_);
    if (ahead < 0) return {CommandOutcome::pending, CommandDenial::none};
    if (ahead > 0) return {CommandOutcome::refused, CommandDenial::other};  // replaced before the loop took it
    if (a.ok) return {CommandOutcome::accepted, CommandDenial::none};
    return {CommandOutcome::refused, denial_for(a.why)};
  }
  control::MissionLimits mission_limits() const noexcept override { return flight_.mission_limits(); }
  bool offer_mission(const control::Mission* m) noexcept override { return flight_.offer_mission(m); }
  HandoverState handover() noexcept override {
    switch (flight_.mission_handover()) {
      case MissionHandover::accepted: return HandoverState::accepted;
      case MissionHandover::refused:
      case MissionHandover::idle: return HandoverState::refused;  // idle: nothing was offered
      case MissionHandover::offered: break;
    }
    return HandoverState::pending;
  }
  void set_current_waypoint(int waypoint) noexcept override { flight_.request_waypoint(waypoint); }

 private:
  FlightControl& flight_;
  std::uint32_t ticket_ = 0;
};

}  // namespace firmware
