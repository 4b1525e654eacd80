#pragma once
// The mission executive: a state machine that flies a Mission with the
// position controller and obeys the failsafe.
//
//   Idle --start() (preflight checks pass)--> Arming (motors idle) --> TakingOff
//   --> ToWaypoint(i) <--> AtWaypoint(i) (hold, capture) --> Landing --touchdown--> Disarmed
// The ground station's buttons (arm, take-off, mission start, land, disarm):
//   Idle --arm_standby() (the same preflight, no mission needed)--> Arming --> ArmedIdle
//   (motors at idle on the floor, no climb; disarms itself after
//   armed_idle_timeout_s without a take-off or a mission start, as PX4's
//   COM_DISARM_PRFLT does) --takeoff(h)--> TakingOff --> Holding (over the
//   take-off point at h) --start_mission()--> ToWaypoint(first) ... ;
//   ArmedIdle --start_mission()--> TakingOff (the mission's height) --> ToWaypoint(first).
//   request_land() from Holding lands; request_disarm() disarms on the floor
//   and in the air only when forced (the motors stop: the vehicle falls).
// Every refusal leaves refusal() (the text) and refusal_kind() (why, for the
// ground station's COMMAND_ACK).
// Arming waits for the autopilot to report its motors running (the motor
// start itself is control/position/low_level_commander.hpp's job) and gives
// up after motor_start_timeout_s.
// The safety pilot's serial-enable switch: while it is off the autopilot
// obeys only the RC, so the executive stops commanding (PilotControl) and
// reports it; when the switch is back it stays there until resume() says the
// mission may go on (then it flies to the waypoint it was flying to, or lands
// if it was landing). request_land() is the operator's "land now".
// Failsafe actions (latched, most severe wins): Warn (an event), Hold (brake
// and hold, then land after hold_timeout_s), LandHere, DescendBlind (level,
// descend on the laser height, or open loop without it), Disarm. The one
// exception: a blind descent whose position has come back (valid for
// blind_recover_s) becomes a controlled landing where the vehicle is
// (FailsafeLand, a Failsafe event with LandHere); latched_failsafe() still
// says DescendBlind, the most severe action of the flight.
//
// load() runs before the flight and may allocate (it validates and copies the
// mission); arm() (the preflight checks) and step() do not, so the image's
// control loop can arm on a request;
// step() runs in the 200 Hz control loop and neither allocates nor locks
// (tests/control/mission/control_step_alloc_test.cpp). Events (phase changes,
// pose-tagged capture requests, warnings, failsafe actions, touchdown) go into
// a fixed-size ring that the caller drains with pop_event().
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "control/failsafe/failsafe.hpp"
#include "control/mission/mission.hpp"
#include "control/position/position_controller.hpp"
#include "control/position/reference_generator.hpp"
#include "hal/kit/result.hpp"
#include "hal/spsc_ring.hpp"

namespace control {

enum class FlightPhase : std::uint8_t {
  idle,
  arming,
  taking_off,
  to_waypoint,
  at_waypoint,
  landing,
  failsafe_hold,
  failsafe_land,
  descend_blind,
  pilot_control,  // the safety pilot flies (serial switch off): nothing is commanded
  disarmed,
  // Appended, so that the values above (the ground link's custom mode) stay.
  armed_idle,  // armed by arm_standby(): motors at idle on the floor, waiting for a take-off
  holding,    // after takeoff(): holding over the take-off point until a mission start or a landing
};
std::string_view to_string(FlightPhase p);

// What the drivers report besides the estimate.
struct HealthInputs {
  hal::TimeNs last_height_ns = 0;     // last valid laser height sample
  hal::TimeNs last_autopilot_ns = 0;  // last status/ack from the ARM7
  hal::TimeNs last_base_ns = 0;       // last base-station heartbeat
  double battery_voltage = 12.0;      // [V]
  // As the autopilot reports them (LL_STATUS, RC_DATA channel 5).
  bool motors_running = true;
  bool serial_enabled = true;  // false: the pilot's switch gives the RC control
};

enum class EventKind : std::uint8_t {
  phase_changed, waypoint_reached, capture_request, warning, failsafe, touchdown,
  pilot_took_over,   // the serial switch went off while armed
  pilot_released,   // the switch is back on; the mission waits for resume()
  resumed,         // resume() accepted
  land_requested,   // request_land() accepted
  hold_requested,   // request_hold() accepted: braking, holding until resume()
  takeoff_requested,  // takeoff() accepted (waypoint -1, position the target)
  disarm_requested,   // request_disarm() accepted (action Disarm when forced in the air)
  idle_timeout,       // ArmedIdle lasted armed_idle_timeout_s: disarmed
};
std::string_view to_string(EventKind k);

// Why a request was refused (refusal_kind()), beside the text.
enum class Refusal : std::uint8_t {
  none,
  preflight,  // a preflight check failed (the text names it): may pass later
  not_now,     // the flight's state does not allow it now (not armed, flying already, no mission)
  invalid,    // the request itself is wrong (a take-off height outside the limits)
  in_air,      // a disarm in the air that was not forced
};
std::string_view to_string(Refusal r);

struct MissionEvent {
  hal::TimeNs t = 0;
  EventKind kind = EventKind::phase_changed;
  FlightPhase phase = FlightPhase::idle;
  int waypoint = -1;
  // The pose when the event happened (for a capture request: the pose to tag the images with).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0, pitch = 0, yaw = 0;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  // position minus the waypoint (WaypointReached, CaptureRequest)
  FailsafeAction action = FailsafeAction::none;
  std::uint32_t reasons = 0;
};

struct ExecutiveConfig {
  PositionControllerConfig controller;
  ReferenceLimits limits;
  FailsafeConfig failsafe;
  double min_height = 0.5;            // lowest waypoint or take-off height [m]
  double arming_s = 1.0;              // motors at idle before take-off
  double idle_thrust = 0.12;
  double airborne_height = 0.15;      // above this, the vehicle is in the air [m]
  double waypoint_tolerance = 0.25;   // reached: within this of the waypoint [m]
  double capture_tolerance = 0.15;    // capture when this close and slower than capture_speed
  double capture_speed = 0.2;         // [m/s]
  double capture_max_tilt = 0.05;     // and roll and pitch within this [rad] (a level, nadir picture)
  double arrival_timeout_s = 15;      // after the reference arrived; then go on, with a warning
  double land_speed = 0.5;            // [m/s]
  double land_speed_low = 0.25;       // below land_slow_height [m/s]
  double land_slow_height = 1.0;      // [m]
  double touchdown_height = 0.3;      // [m]
  double touchdown_speed = 0.15;      // [m/s]
  double touchdown_s = 0.5;           // conditions must hold this long
  // Below land_slow_height the descent stops while the vehicle is more than
  // land_align_off from its landing point (a gust in the last metre), and
  // goes on once it is back within land_align_back; at most land_align_max_s
  // in all, then it descends whatever the wind does.
  double land_align_off = 0.06;       // [m]
  double land_align_back = 0.03;      // [m]
  double land_align_max_s = 12.0;     // [s]
  double hold_timeout_s = 8;          // failsafe hold, then land
  // ArmedIdle: disarm after this long without a take-off or a mission start
  // (PX4's COM_DISARM_PRFLT, 10 s by default there too). <= 0: never.
  double armed_idle_timeout_s = 10;
  // takeoff() without a height (NaN) and without a loaded mission climbs to this [m].
  double default_takeoff_height = 1.5;
  double motor_start_timeout_s = 5;   // Arming: the autopilot must report its motors running by then
  double blind_thrust_factor = 0.94;  // open-loop blind descent: fraction of hover thrust
  double blind_extra_s = 2.0;         // open-loop descent lasts the fall time plus this
  // A blind descent is not for ever: once the position has been valid this
  // long (and no rule demands the blind descent any more) the vehicle lands
  // under control where it is (FailsafeLand). <= 0: the blind descent stays.
  double blind_recover_s = 1.0;
  std::uint32_t event_capacity = 256;
};

struct ExecutiveOutput {
  msg::AttitudeThrustSetpoint setpoint;
  Reference reference;
  FlightPhase phase = FlightPhase::idle;
  FailsafeDecision failsafe;  // this step's decision (unlatched)
  FailsafeAction latched = FailsafeAction::none;
  // False while the safety pilot flies (PilotControl with the switch off):
  // then nothing may be sent to the autopilot.
  bool commanding = true;
};

class MissionExecutive {
 public:
  explicit MissionExecutive(const ExecutiveConfig& cfg = {});

  // Preflight checks and arming. On success the phase becomes Arming;
  // otherwise the error says why (failed_precondition: a preflight check or
  // flying already; invalid_argument: the mission, naming the waypoint and
  // field) and the phase stays as it was.
  hal::kit::Status start(const Mission& mission, hal::TimeNs now, const msg::VehicleEstimate& est,
                         const HealthInputs& health);
  // start() in two halves. load(): validates and keeps the mission
  // (invalid_argument naming the item and field). arm(): the preflight checks
  // on the loaded mission, then Arming; false with refusal() saying why.
  // Neither is possible while armed(); after a flight a new one may start.
  hal::kit::Status load(const Mission& mission);
  bool arm(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health);
  std::string_view refusal() const { return refusal_.data(); }
  Refusal refusal_kind() const { return refusal_kind_; }

  // The ground station's arm: the preflight checks of arm() without needing
  // a mission, then Arming and ArmedIdle (motors at idle, no climb). False
  // with refusal() saying why.
  bool arm_standby(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health);
  // From ArmedIdle: climb to `height` over where the vehicle stands, then
  // Holding. NaN: the loaded mission's take-off height, or
  // default_takeoff_height without one. Refused (Invalid) below min_height or
  // outside the fence, (NotNow) in any other phase.
  bool takeoff(hal::TimeNs now, const msg::VehicleEstimate& est, double height);
  // Mission start in any phase: from the floor (Idle, Disarmed) arm() and
  // fly; from ArmedIdle take off to the mission's height and fly; from
  // Holding fly to the first waypoint. Refused without a loaded mission or in
  // another phase (flying one already, landing, a failsafe, the pilot).
  bool start_mission(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health);
  // Disarm: on the floor (not yet airborne) at once; in the air only when
  // `force` (the motors stop), else refused (InAir); never while the safety
  // pilot flies (the autopilot would not obey).
  bool request_disarm(hal::TimeNs now, const msg::VehicleEstimate& est, bool force);
  bool loaded() const { return loaded_; }

  // The limits load() validates against (the fence, heights, speed): a
  // mission assembled elsewhere (the ground link's upload) is validated
  // with these before adopt().
  MissionLimits limits() const;
  // For the control loop: takes a mission already validated against
  // limits(), without allocating (the executive's waypoint storage is
  // reserved for limits().max_waypoints at construction); nullptr unloads.
  // False, and nothing changes, while armed() or when it would not fit.
  bool adopt(const Mission* validated);
  // The waypoint to fly to next: in flight (ToWaypoint, AtWaypoint) at
  // once; before a start, where the flight goes after the take-off. False
  // (nothing changes) for an index outside the mission or in another phase.
  bool set_current(int waypoint, hal::TimeNs now, const msg::VehicleEstimate& est);

  // One control cycle.
  const ExecutiveOutput& step(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health);

  // After the pilot gave control back (serial switch on again), or after a
  // request_hold(): go on with the mission from where the vehicle is.
  // Refused (false, with the reason in `why`) unless paused or in
  // PilotControl with the switch on.
  bool resume(hal::TimeNs now, const msg::VehicleEstimate& est, const char** why = nullptr);
  // Land where the vehicle is (airborne), or disarm (armed on the floor).
  // In PilotControl the landing is what resume() then does. False when there
  // is nothing to land (idle, disarmed, already landing).
  bool request_land(hal::TimeNs now, const msg::VehicleEstimate& est);
  // The operator's hold (the ground's DO_PAUSE_CONTINUE 0): taking off or
  // flying the mission, brake and hold where the vehicle is (the phase
  // stays, paused() says so) until resume() goes on: the take-off or the
  // waypoint it was flying to, again. The failsafe keeps its rules meanwhile;
  // any phase change ends the pause. False in any other phase or paused already.
  bool request_hold(hal::TimeNs now, const msg::VehicleEstimate& est);
  bool paused() const { return paused_; }
  // True from start() until the motors are off again: the process must not
  // exit while this holds.
  bool armed() const { return phase_ != FlightPhase::idle && phase_ != FlightPhase::disarmed; }

  bool pop_event(MissionEvent& e) { return events_.try_pop(e); }
  std::uint64_t events_dropped() const { return events_.dropped(); }

  FlightPhase phase() const { return phase_; }
  int waypoint_index() const { return wp_index_; }
  FailsafeAction latched_failsafe() const { return latched_; }
  std::uint32_t latched_reasons() const { return latched_reasons_; }
  const PositionController& controller() const { return controller_; }
  const ExecutiveConfig& config() const { return cfg_; }
  std::uint32_t captures_requested() const { return captures_; }
  bool airborne() const { return airborne_; }

 private:
  void set_phase(FlightPhase p, hal::TimeNs now, const msg::VehicleEstimate& est);
  bool refuse(const char* what, std::uint32_t reasons = 0);  // a preflight check
  bool refuse_as(Refusal kind, const char* what);
  bool preflight(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health);
  void begin_arming(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health, bool standby);
  void pilot_step(hal::TimeNs now, const msg::VehicleEstimate& est, const HealthInputs& health);
  void emit(EventKind k, hal::TimeNs now, const msg::VehicleEstimate& est, int wp = -1);
  void emit(EventKind k, hal::TimeNs now, const msg::VehicleEstimate& est, int wp, FailsafeAction a, std::uint32_t reasons);
  void go_to_waypoint(int i, hal::TimeNs now, const msg::VehicleEstimate& est);
  void begin_landing(FlightPhase p, hal::TimeNs now, const msg::VehicleEstimate& est);
  void after_waypoint(hal::TimeNs now, const msg::VehicleEstimate& est);
  void apply_failsafe(const FailsafeDecision& d, hal::TimeNs now, const msg::VehicleEstimate& est);
  bool touchdown(const msg::VehicleEstimate& est, double height, double dt);
  msg::AttitudeThrustSetpoint blind_step(const msg::VehicleEstimate& est, const HealthInputs& health, hal::TimeNs now, double dt);
  Eigen::Vector3d waypoint_position(int i) const;

  ExecutiveConfig cfg_;
  Mission mission_;
  bool loaded_ = false;
  int first_waypoint_ = 0;  // where the flight goes after the take-off (set_current before a start)
  std::array<char, 192> refusal_{};
  Refusal refusal_kind_ = Refusal::none;
  bool standby_ = false;       // Arming ends in ArmedIdle (arm_standby), not in a take-off
  bool takeoff_only_ = false;  // TakingOff ends in Holding (takeoff()), not at the first waypoint
  double takeoff_target_ = 0;  // the height TakingOff climbs to [m]
  PositionController controller_;
  ReferenceGenerator reference_;
  hal::SpscRing<MissionEvent> events_;
  ExecutiveOutput out_;

  FlightPhase phase_ = FlightPhase::idle;
  hal::TimeNs phase_since_ = 0;
  hal::TimeNs last_now_ = 0;
  bool have_last_now_ = false;
  int wp_index_ = -1;
  bool captured_ = false;
  bool reached_ = false;
  hal::TimeNs reference_arrived_ = -1;
  hal::TimeNs hold_since_ = 0;
  bool airborne_ = false;
  bool descending_ = false;
  bool slow_descent_ = false;
  bool aligning_ = false;     // the descent stopped: blown off the landing point
  double aligning_s_ = 0;     // how long it has stopped in this landing [s]
  double touchdown_timer_ = 0;
  FailsafeAction latched_ = FailsafeAction::none;    // the most severe action of the flight
  FailsafeAction in_force_ = FailsafeAction::none;  // what the vehicle does now (only a blind descent steps down)
  std::uint32_t latched_reasons_ = 0;
  std::uint32_t warned_reasons_ = 0;
  std::uint32_t last_reset_count_ = 0;
  std::uint32_t captures_ = 0;
  hal::TimeNs motors_since_ = -1;  // Arming: when the autopilot first reported its motors running
  // PilotControl: the phase the pilot interrupted, whether the switch is
  // back, and whether a landing was asked for meanwhile.
  FlightPhase interrupted_ = FlightPhase::idle;
  bool pilot_released_ = false;
  bool paused_ = false;  // request_hold()
  bool land_on_resume_ = false;
  // Descend blind.
  double blind_height_start_ = 0;
  double blind_last_height_ = 0;
  double blind_vz_ = 0;
  bool blind_have_height_ = false;
  double blind_good_s_ = 0;  // how long the position has been back in a blind descent
};

}  // namespace control
