#pragma once
// The vehicle's end of the MAVLink v2 base-station link (issue 13), on the
// codec of drivers/mavlink and any hal::DatagramPort (UDP on the vehicle,
// an in-process pair in tests). step(in) is called from a fixed-rate loop:
// it reads what arrived, answers it, and sends the telemetry streams that are
// due. Everything is sized at construction: step() allocates nothing, takes
// no lock and never waits (tests/firmware/ground_link/ground_link_alloc_test.cpp).
//
// Out (each stream at its own rate; 0 Hz turns it off):
//   HEARTBEAT           MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_GENERIC; base mode
//                       CUSTOM_MODE_ENABLED (+ SAFETY_ARMED, GUIDED and AUTO
//                       while the executive flies a mission, MANUAL_INPUT while
//                       the safety pilot has it); custom mode the flight phase
//                       (control::FlightPhase's value); system status from the phase
//   SYS_STATUS, BATTERY_STATUS  the battery voltage and remaining charge
//   ATTITUDE            roll, pitch, yaw (and rates) converted to NED/FRD
//   LOCAL_POSITION_NED  position and velocity converted to NED (when valid)
//   EXTENDED_SYS_STATE  landed state from the phase
//   ESTIMATOR_STATUS    which parts of the state are estimated (flags) and
//                       the horizontal and vertical 1-sigma accuracy
//   CAMERA_IMAGE_CAPTURED  each capture the catalog stored: its id, time,
//                       attitude and place (through the reference point),
//                       with its local pose in a STATUSTEXT
//   STATUSTEXT          a source going out of use (with why) or back, a new
//                       failsafe latch (action and reasons), a request
//                       the flight refused (its reason), a command rejected
//                       for its signature
// In:
//   HEARTBEAT (type GCS) the link is alive until link_timeout passes without one
//   TIMESYNC            a request (tc1 0) is answered (signed, as all we send,
//                       when we have a key); an answer to ours sets its sender's
//                       clock offset, with a key only when signed with it
//   VISION_POSITION_ESTIMATE, ATT_POS_MOCAP  (NED) into the tracker ring as
//                       estimation::fusion::TrackerInput (W), with its time.
//                       With a vehicle key only from a frame signed with it
//                       (they move the estimate, so the flight): unsigned,
//                       badly signed or replayed ones are counted and a
//                       STATUSTEXT says so (at most every fix_denial_report)
//   COMMAND_LONG, COMMAND_INT  arm, disarm, take-off, land, pause/continue,
//                       a return to a captured image (kCmdRevisitImage, RevisitPlanner),
//                       mission start (COMMAND_INT's position fields are not
//                       used by any of them); each answered with COMMAND_ACK. Accepted only
//                       from a frame signed with the vehicle key and verified;
//                       unsigned, badly signed or replayed -> MAV_RESULT_DENIED,
//                       counted by reason, and a STATUSTEXT saying why.
//   PARAM_REQUEST_LIST, PARAM_REQUEST_READ, PARAM_SET  the parameter protocol
//                       (ground_link_params.cpp): the vehicle description's
//                       values, read-only, and the stream rates SR_*, settable
//                       by a signed PARAM_SET; answered with PARAM_VALUE.
//
// Frames. Ours (DESIGN.md): W has z up (x and y in the floor plane, x
// "forward" of the hold), the body is x forward, y left, z up. MAVLink's
// local frame is NED with an FRD body. We take W's x as north: NED = (x, -y, -z),
// and for the body FLU -> FRD: roll stays, pitch and yaw change sign (the
// same for the rates). The conversion is its own functions below, tested.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "control/failsafe/failsafe.hpp"
#include "control/mission/mission_executive.hpp"
#include "drivers/mavlink/mavlink_messages.hpp"
#include "estimation/fusion/fusion_types.hpp"
#include "firmware/ground_link/link_parameters.hpp"
#include "hal/datagram_port.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/time.hpp"

namespace firmware {

// --- MAVLink enum values used here (common.xml / minimal.xml) ----------------
namespace mav {
inline constexpr std::uint8_t kTypeQuadrotor = 2, kTypeGcs = 6;
inline constexpr std::uint8_t kAutopilotGeneric = 0;
inline constexpr std::uint8_t kModeFlagCustomModeEnabled = 1, kModeFlagAutoEnabled = 4, kModeFlagGuidedEnabled = 8,
                              kModeFlagManualInputEnabled = 64, kModeFlagSafetyArmed = 128;
inline constexpr std::uint8_t kStateStandby = 3, kStateActive = 4, kStateCritical = 5, kStateEmergency = 6;
inline constexpr std::uint8_t kLandedOnGround = 1, kLandedInAir = 2, kLandedTakeoff = 3, kLandedLanding = 4;
inline constexpr std::uint16_t kCmdNavLand = 21, kCmdNavTakeoff = 22, kCmdDoPauseContinue = 193,
                               kCmdMissionStart = 300, kCmdComponentArmDisarm = 400;
inline constexpr std::uint8_t kResultAccepted = 0, kResultTemporarilyRejected = 1, kResultDenied = 2,
                              kResultUnsupported = 3, kResultFailed = 4;
inline constexpr std::uint8_t kSeverityCritical = 2, kSeverityError = 3, kSeverityWarning = 4, kSeverityInfo = 6;
inline constexpr std::uint8_t kBatteryFunctionAll = 1, kBatteryTypeLipo = 1;
// MAV_MISSION_RESULT
inline constexpr std::uint8_t kMissionAccepted = 0, kMissionError = 1, kMissionUnsupportedFrame = 2,
                              kMissionUnsupported = 3, kMissionNoSpace = 4, kMissionInvalid = 5,
                              kMissionInvalidParam1 = 6, kMissionInvalidParam5 = 10, kMissionInvalidParam6 = 11,
                              kMissionInvalidParam7 = 12, kMissionInvalidSequence = 13, kMissionDenied = 14,
                              kMissionOperationCancelled = 15;
// MAV_MISSION_TYPE, MISSION_STATE
inline constexpr std::uint8_t kMissionTypeMission = 0, kMissionTypeAll = 255;
inline constexpr std::uint8_t kMissionStateNoMission = 1, kMissionStateNotStarted = 2, kMissionStateActive = 3,
                              kMissionStateComplete = 5;
inline constexpr std::uint16_t kCmdNavWaypoint = 16, kCmdDoChangeSpeed = 178, kCmdImageStartCapture = 2000;
// Ours: MAV_CMD_USER_1 (common.xml leaves 31010..31014 to the user) is the
// return to a captured image: param1 the catalog's image id, param2 the
// camera's stand-off above the floor [m] (NaN: back to the image's pose).
inline constexpr std::uint16_t kCmdRevisitImage = 31010;
}  // namespace mav

// --- frame conversion (W/FLU <-> NED/FRD), see the header comment ------------
struct Ned {
  double north = 0, east = 0, down = 0;
};
constexpr Ned to_ned(double x, double y, double z) noexcept { return {x, -y, -z}; }
constexpr void from_ned(double north, double east, double down, double& x, double& y, double& z) noexcept {
  x = north;
  y = -east;
  z = -down;
}
struct EulerFrd {
  double roll = 0, pitch = 0, yaw = 0;
};
// Euler angles (ZYX) of the FLU body in W to those of the FRD body in NED.
constexpr EulerFrd to_frd(double roll, double pitch, double yaw) noexcept { return {roll, -pitch, -yaw}; }

// --- what the endpoint hands to the flight -----------------------------------
enum class GroundCommand : std::uint8_t { arm, disarm, take_off, land, hold, resume, mission_start };
const char* to_string(GroundCommand c) noexcept;
// MAV_CMD_COMPONENT_ARM_DISARM's param2 that forces a disarm in the air (common.xml).
inline constexpr float kForceArmDisarm = 21196.0f;

enum class CommandOutcome : std::uint8_t {
  accepted,     // done (or handed to a flight that answers nothing more)
  unsupported,  // the flight has no such request
  busy,         // the flight cannot take it now (try again)
  pending,      // handed to the flight: CommandSink::poll() gives its answer later
  refused,      // the flight refused it (CommandAnswer says why)
};

// What a command carries besides its kind.
struct CommandArgs {
  double takeoff_height = std::numeric_limits<double>::quiet_NaN();  // TakeOff [m] (NaN: the default)
  bool force = false;  // Disarm: also in the air (MAV_CMD_COMPONENT_ARM_DISARM param2 = 21196)
};

enum class HandoverState : std::uint8_t { pending, accepted, refused };

// Why a flight-changing frame (a command, a mission change, a PARAM_SET) was
// denied. A denied command's COMMAND_ACK carries it in result_param2 (the
// values below, 0 not denied), beside the STATUSTEXT `cmd N denied: <reason>`,
// so that a ground station tells an unsigned command from a replayed one
// without parsing text.
enum class CommandDenial : std::uint8_t {
  none = 0, no_key = 1, not_signed = 2, bad_signature = 3, replayed = 4, stale = 5, other = 6,
  // The flight's own refusals of a well-signed command (its STATUSTEXT `refused: ...` gives the text):
  preflight = 7,  // a preflight check failed (MAV_RESULT_TEMPORARILY_REJECTED)
  not_now = 8,     // not in this state: not armed, flying already, no mission (TEMPORARILY_REJECTED)
  invalid = 9,    // the parameters: a take-off height outside the limits (DENIED)
  in_air = 10,     // a disarm in the air without param2 = 21196 (DENIED)
  no_answer = 11,  // the flight did not answer within command_answer_timeout (MAV_RESULT_FAILED)
  // A revisit (kCmdRevisitImage), DENIED:
  no_catalog = 12,       // the vehicle has no image catalog (no --catalog)
  unknown_image = 13,    // no image with param1's id in the catalog
  mission_refused = 14,  // the revisit mission failed validation (the STATUSTEXT names item and field)
};

// What a revisit's planning gave (RevisitPlanner::plan).
enum class RevisitOutcome : std::uint8_t { planned, unknown_image, invalid };

// Plans the return to a captured image (firmware/ground_link/catalog_revisits.hpp
// over the image catalog). Called from step(): must not block or allocate.
class RevisitPlanner {
 public:
  virtual ~RevisitPlanner() = default;
  // Image `id`'s revisit mission into `out` (the ground link reserved its
  // waypoints: assign without allocating); standoff NaN: back to the image's
  // pose. Not kPlanned: `why` (a NUL-terminated text of at most why_size) says why.
  virtual RevisitOutcome plan(std::int64_t id, double standoff, control::Mission& out, char* why,
                              std::size_t why_size) noexcept = 0;
};

// The flight's answer to a command submit() left kPending.
struct CommandAnswer {
  CommandOutcome outcome = CommandOutcome::pending;  // kPending (not yet), kAccepted or kRefused
  CommandDenial why = CommandDenial::none;           // kRefused: why
};

// The flight's side of the commands and the mission
// (firmware/ground_link/flight_commands.hpp is the one over FlightControl).
// Called from step(): must not block.
class CommandSink {
 public:
  virtual ~CommandSink() = default;
  virtual CommandOutcome submit(GroundCommand c, const CommandArgs& args) noexcept = 0;
  // After submit() said kPending: the answer, kPending until the flight has one.
  virtual CommandAnswer poll() noexcept { return {CommandOutcome::accepted, CommandDenial::none}; }
  // What an uploaded mission is validated against (the executive's limits).
  virtual control::MissionLimits mission_limits() const noexcept = 0;
  // Hands a validated mission to the flight (nullptr: clear it); *m stays
  // untouched by the link until handover() says kAccepted or kRefused.
  // False when the flight cannot take one now.
  virtual bool offer_mission(const control::Mission* m) noexcept = 0;
  virtual HandoverState handover() noexcept = 0;
  // MISSION_SET_CURRENT: fly to this waypoint (a refusal comes back as the flight's refusal).
  virtual void set_current_waypoint(int waypoint) noexcept = 0;
};

// The vehicle's state this cycle, as the loop that steps the endpoint sees it
// (FlightControl's status and the estimate).
struct GroundLinkInputs {
  hal::TimeNs now = 0;       // the monotonic clock
  std::int64_t unix_ns = 0;  // wall clock, for the signing timestamps (0: unknown)
  control::FlightPhase phase = control::FlightPhase::idle;
  bool armed = false;
  control::FailsafeAction latched = control::FailsafeAction::none;
  std::uint32_t latched_reasons = 0;
  // The flight's last refusal and its counter (FlightStatus::refused/refusal/refusals).
  std::uint32_t refusals = 0;
  const char* refusal = "";
  bool position_valid = false;
  double x = 0, y = 0, z = 0;        // W [m]
  double vx = 0, vy = 0, vz = 0;     // W [m/s]
  double roll = 0, pitch = 0, yaw = 0;            // FLU in W [rad]
  double roll_rate = 0, pitch_rate = 0, yaw_rate = 0;  // body FLU [rad/s]
  double battery_v = 0;              // 0: unknown
  int battery_remaining_pct = -1;    // -1: unknown
  int waypoint = -1;                 // the executive's waypoint (FlightStatus::waypoint; -1: none yet)
  // The estimator's health: ESTIMATOR_STATUS, and a STATUSTEXT when a
  // source goes out of use or comes back (FusedEstimate's fields).
  bool height_valid = false;
  bool imu_ok = false;
  double position_sigma = 0, height_sigma = 0;  // 1 sigma [m]
  struct SourceState {
    bool enabled = false, active = false;
    estimation::fusion::OutReason reason = estimation::fusion::OutReason::never_seen;
  };
  std::array<SourceState, estimation::fusion::kSourceCount> sources{};
};

// A capture the catalog stored, as the ground link reports it
// (CAMERA_IMAGE_CAPTURED, and a STATUSTEXT with its local pose).
struct CapturedImage {
  std::int64_t id = 0;        // the catalog's id (mav-catalog DIR revisit ID)
  hal::TimeNs t = 0;          // exposure, monotonic clock
  std::int64_t wall_ns = 0;   // UTC, 0: unknown
  double x = 0, y = 0, z = 0;  // W [m]
  double roll = 0, pitch = 0, yaw = 0;  // FLU in W [rad]
  bool position_valid = false;
};

struct GroundLinkRates {  // [Hz]; 0 turns a stream off
  double heartbeat = 1, sys_status = 1, battery_status = 1, attitude = 10, local_position = 10, extended_sys_state = 1;
  double mission_current = 1;
  double origin = 0.2;  // GPS_GLOBAL_ORIGIN and HOME_POSITION (only with a reference point)
  // TIMESYNC requests to the ground station; its answers give the offset of
  // its clock, which puts the fixes' times on ours. 0: no requests, fixes
  // use remote_time_offset.
  double timesync = 0.5;
  double estimator_status = 1;  // ESTIMATOR_STATUS
};

struct GroundLinkConfig {
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 1;  // MAV_COMP_ID_AUTOPILOT1
  GroundLinkRates rates{};
  hal::TimeNs link_timeout = 3 * hal::kNsPerS;  // no GCS heartbeat for this long: the link is down
  // A command the flight answers later (kPending): its COMMAND_ACK waits for
  // the answer at most this long, then says MAV_RESULT_FAILED (kNoAnswer).
  // Meanwhile other commands are answered TEMPORARILY_REJECTED (busy).
  hal::TimeNs command_answer_timeout = 500 * hal::kNsPerMs;
  // The vehicle key: commands must come signed with it. Without one every
  // command is denied (there is no unsigned mode).
  bool have_key = false;
  drivers::mavlink::SigningKey key{};
  std::uint8_t link_id = 0;
  bool sign_outgoing = true;  // sign telemetry too when a key is set
  // true: each receive() is one whole datagram (UDP); false: a byte stream
  // (a serial radio) whose frames may span reads.
  bool datagram_boundaries = true;
  // Position fixes: their time is usec * 1000 + their sender's clock offset,
  // measured by TIMESYNC (rates.timesync), or until one is measured (or
  // with rates.timesync 0) remote_time_offset (0: the sender stamps on our
  // monotonic clock). Fixes older
  // than max_fix_age or more than max_fix_lead in the future are refused.
  hal::TimeNs remote_time_offset = 0;
  hal::TimeNs max_fix_age = 500 * hal::kNsPerMs;
  hal::TimeNs max_fix_lead = 50 * hal::kNsPerMs;
  double default_fix_sigma = 0.01;  // [m] when the message has no covariance
  hal::TimeNs fix_denial_report = 5 * hal::kNsPerS;  // refused fixes: one STATUSTEXT per this at most
  // Rate limits on what comes in, per step. At most max_datagrams_per_step
  // reads (datagrams; chunks of a byte stream); the rest wait in the port
  // (the socket's buffer: the kernel drops what does not fit). Of the
  // datagrams read, at most max_decoded_per_step are decoded, and at most
  // max_datagrams_per_sender_per_step from one sender: its system id, from
  // the first frame's header before anything is decoded (a datagram that
  // does not start with a frame is the sender "unframed", 256). Those beyond
  // a budget are dropped undecoded and counted, so a flood from one sender
  // costs a read each and never starves another sender's commands. The
  // per-sender budget needs datagram boundaries (UDP): a byte stream's
  // chunks are not one sender's.
  int max_datagrams_per_step = 128;
  int max_decoded_per_step = 32;
  int max_datagrams_per_sender_per_step = 8;
  // The hold's reference point (firmware/vehicles/pelican.yaml's `reference`):
  // sent as GPS_GLOBAL_ORIGIN and HOME_POSITION, and global-frame mission
  // items are projected through it. Without one they are refused.
  bool have_reference = false;
  control::GeoReference reference{};
  // The mission protocol (mavlink.io's): each MISSION_REQUEST_INT (or, in a
  // download, the MISSION_COUNT) is repeated after mission_timeout, at most
  // mission_retries times, then the transfer is cancelled.
  hal::TimeNs mission_timeout = 1500 * hal::kNsPerMs;
  int mission_retries = 5;
  std::size_t max_mission_items = 600;  // uploads with more are refused (MAV_MISSION_NO_SPACE)
  // The parameter protocol: these (the vehicle description's values,
  // vehicle_parameters(), read-only), then the link's own stream rates SR_*
  // [Hz], settable from 0 (off) to kMaxStreamRate. A list request's
  // PARAM_VALUEs go out at param_rate, inside the radio's bandwidth.
  std::vector<LinkParameter> parameters;
  double param_rate = 40;  // [Hz]
};

inline constexpr float kMaxStreamRate = 50.0f;  // [Hz] the highest rate SR_* takes

struct GroundLinkCounters {
  std::uint64_t frames_in = 0, frames_out = 0, bytes_out = 0;
  std::uint64_t datagrams_in = 0, bytes_in = 0;  // read from the port (at most max_datagrams_per_step a step)
  // Read but dropped undecoded: beyond their sender's budget (GroundLink::rate_limited(sender) by sender), or
  // beyond max_decoded_per_step.
  std::uint64_t datagrams_rate_limited = 0, datagrams_over_budget = 0;
  std::uint64_t send_failures = 0;        // the port refused a frame (its own counters say why)
  std::uint64_t receive_failures = 0;
  std::uint64_t decode_errors = 0;        // the decoder's, by reason there
  std::uint64_t gcs_heartbeats = 0;
  std::uint64_t link_losses = 0;          // alive -> not alive
  std::uint64_t fixes = 0, fixes_dropped_ring_full = 0, fixes_stale = 0, fixes_future = 0, fixes_not_finite = 0;
  // With a key, fixes move the estimate only when signed with it: the others are refused here.
  std::uint64_t fixes_unsigned = 0, fixes_bad_signature = 0;  // bad_signature: also replayed and stale stamps
  std::uint64_t commands = 0, commands_accepted = 0;
  std::uint64_t commands_unsigned = 0, commands_bad_signature = 0, commands_replayed = 0, commands_stale = 0,
                commands_other_rejection = 0;
  std::uint64_t commands_not_for_us = 0, commands_unsupported = 0, commands_busy = 0;
  std::uint64_t commands_refused = 0, commands_unanswered = 0;  // by the flight; no answer in time
  std::uint64_t statustexts = 0, statustexts_dropped = 0;
  // The mission protocol. Uploads, clears and set-current change the mission:
  // denied unless signed with the vehicle key (counted by reason as the commands are).
  std::uint64_t mission_uploads = 0, mission_uploads_accepted = 0, mission_uploads_refused = 0;
  std::uint64_t mission_items_in = 0, mission_items_out_of_sequence = 0, mission_retries = 0, mission_timeouts = 0;
  std::uint64_t mission_downloads = 0, mission_clears = 0, mission_set_current = 0, mission_busy = 0;
  std::uint64_t mission_unsigned = 0, mission_bad_signature = 0, mission_replayed = 0, mission_stale = 0,
                mission_other_rejection = 0;
  std::uint64_t mission_not_for_us = 0, mission_unsupported_type = 0;
  std::uint64_t timesync_requests_answered = 0, timesync_offsets = 0, timesync_rejected = 0;
  // With a key, an answer to our TIMESYNC request sets its sender's clock offset only when signed
  // with it (as the fixes it times): unsigned answers and badly signed, stale or replayed ones are refused.
  std::uint64_t timesync_unsigned = 0, timesync_bad_signature = 0;
  // The parameter protocol. A PARAM_SET changes the vehicle: denied unless
  // signed (param_set_denied counts every denial reason together).
  std::uint64_t captures_reported = 0, captures_dropped = 0;  // CAMERA_IMAGE_CAPTURED
  std::uint64_t param_lists = 0, param_reads = 0, param_values_out = 0, param_unknown = 0, param_not_for_us = 0;
  std::uint64_t param_sets = 0, param_sets_accepted = 0, param_set_denied = 0, param_set_read_only = 0,
                param_set_out_of_range = 0;
  // Returns to a captured image (kCmdRevisitImage), signed: planned, validated, loaded.
  std::uint64_t revisits = 0, revisits_accepted = 0, revisits_denied = 0;
};

class GroundLink {
 public:
  // tracker: the estimation loop's tracker ring (nullptr: fixes are counted and dropped).
  // Allocates the mission storage (items and waypoints) once, here.
  GroundLink(const GroundLinkConfig& config, hal::DatagramPort& port, CommandSink& commands,
             hal::SpscRing<estimation::fusion::TrackerInput>* tracker);

  // The mission the flight has (a file's, loaded before the loop runs): what
  // a download returns, as items in MAV_FRAME_LOCAL_NED.
  void set_mission(const control::Mission& m) noexcept;
  // The catalog stored a capture: CAMERA_IMAGE_CAPTURED (and its local pose
  // as a STATUSTEXT) go out in the next step. false: more than kCapturedQueue
  // waiting (counted in captures_dropped).
  bool image_captured(const CapturedImage& c) noexcept;
  // The executive reached waypoint i (its WaypointReached event): MISSION_ITEM_REACHED goes out.
  void waypoint_reached(int waypoint) noexcept;
  // Where a revisit command's mission comes from (nullptr, the default: every revisit is denied, "no catalog").
  void set_revisit_planner(RevisitPlanner* planner) noexcept { planner_ = planner; }
  // The mission items the vehicle has (the last accepted upload, or set_mission's).
  std::size_t mission_items() const noexcept { return active_count_; }
  const drivers::mavlink::MissionItemInt& mission_item(std::size_t i) const noexcept { return active_[i]; }

  void step(const GroundLinkInputs& in) noexcept;

  bool link_alive() const noexcept { return link_alive_; }
  hal::TimeNs last_gcs_heartbeat() const noexcept { return last_gcs_heartbeat_; }
  const GroundLinkCounters& counters() const noexcept { return c_; }
  // Datagrams of system id `sender` (kUnframedSender: not starting with a frame) dropped for its budget.
  static constexpr std::size_t kUnframedSender = 256;
  std::uint64_t rate_limited(std::size_t sender) const noexcept {
    return sender < rate_limited_.size() ? rate_limited_[sender] : 0;
  }
  const drivers::mavlink::MavlinkDecoder& decoder() const noexcept { return decoder_; }

  // Queues a STATUSTEXT (cut to 50 characters) for the next step; false when the queue is full (counted).
  bool queue_statustext(std::uint8_t severity, const char* text) noexcept;
  // A longer text as chunks of one STATUSTEXT id (common.xml: chunk_seq, the last chunk NUL-terminated).
  bool queue_statustext_long(std::uint8_t severity, const char* text) noexcept;

 private:
  struct Stream {
    hal::TimeNs period = 0;  // 0: off
    hal::TimeNs next = 0;
  };
  enum StreamId {
    kHeartbeat, kSysStatus, kBattery, kAttitude, kLocalPosition, kExtSysState, kMissionCurrentStream, kOrigin,
    kTimesyncStream, kEstimatorStatus, kStreamCount
  };
  static constexpr std::size_t kTextQueue = 16;
  struct Text {
    std::uint8_t severity = 0;
    std::array<char, 50> text{};
    std::uint16_t id = 0;
    std::uint8_t chunk_seq = 0;
  };
  enum class Xfer : std::uint8_t { idle, uploading, handing_over, downloading };
  using Deny = CommandDenial;

  void receive(const GroundLinkInputs& in) noexcept;
  void handle_event(drivers::mavlink::MavlinkEvent e, const GroundLinkInputs& in) noexcept;
  void handle_frame(const drivers::mavlink::Frame& f, const GroundLinkInputs& in) noexcept;
  void handle_command(const drivers::mavlink::Frame& f, bool rejected, drivers::mavlink::MavlinkError why) noexcept;
  void poll_command(hal::TimeNs now) noexcept;
  void handle_revisit(const drivers::mavlink::Frame& f, float image_id, float standoff) noexcept;
  void answer_revisit(std::uint8_t result, CommandDenial why, const char* text, std::uint8_t severity) noexcept;
  void handle_fix(std::uint8_t sender, hal::TimeNs t_remote_us_ns, double n, double e, double d, const float* cov,
                  const GroundLinkInputs& in) noexcept;
  void watch_flight(const GroundLinkInputs& in) noexcept;
  bool fix_signed(const drivers::mavlink::Frame& f) noexcept;  // false: refused (counted, reported)
  void report_fix_denial(const char* why) noexcept;
  void watch_sources(const GroundLinkInputs& in) noexcept;
  Deny authorise(const drivers::mavlink::Frame& f, bool rejected, drivers::mavlink::MavlinkError why) const noexcept;
  void handle_mission(const drivers::mavlink::Frame& f, bool rejected, drivers::mavlink::MavlinkError why,
                      const GroundLinkInputs& in) noexcept;
  void mission_count(const drivers::mavlink::Frame& f, const GroundLinkInputs& in) noexcept;
  void mission_item(const drivers::mavlink::Frame& f) noexcept;
  void mission_request(const drivers::mavlink::Frame& f) noexcept;
  void mission_step(const GroundLinkInputs& in) noexcept;
  void finish_upload() noexcept;
  void send_mission_ack(std::uint8_t sys, std::uint8_t comp, std::uint8_t result, std::uint8_t type = 0) noexcept;
  void send_mission_request() noexcept;
  void send_mission_current(const GroundLinkInputs& in) noexcept;
  void refuse_upload(std::uint8_t result, const char* text) noexcept;
  void handle_timesync(const drivers::mavlink::Frame& f, const GroundLinkInputs& in) noexcept;
  void handle_param(const drivers::mavlink::Frame& f, bool rejected, drivers::mavlink::MavlinkError why,
                    const GroundLinkInputs& in) noexcept;
  void param_set(const drivers::mavlink::Frame& f, bool rejected, drivers::mavlink::MavlinkError why,
                 const GroundLinkInputs& in) noexcept;
  void param_step(const GroundLinkInputs& in) noexcept;
  void send_param(std::size_t index) noexcept;
  void queue_param_answer(std::size_t index) noexcept;
  bool param_for_us(std::uint8_t system, std::uint8_t component) noexcept;  // a PARAM_VALUE in the next step (once)
  int find_param(const std::array<char, 16>& id) const noexcept;  // -1: none
  void apply_stream_rate(std::size_t index, const GroundLinkInputs& in) noexcept;
  void set_stream_period(std::size_t stream, double hz) noexcept;
  void send_streams(const GroundLinkInputs& in) noexcept;
  void send_captures() noexcept;
  template <class M>
  void send(const M& m) noexcept;

  GroundLinkConfig cfg_;
  hal::DatagramPort& port_;
  CommandSink& commands_;
  hal::SpscRing<estimation::fusion::TrackerInput>* tracker_;
  drivers::mavlink::MavlinkDecoder decoder_;
  drivers::mavlink::Signer signer_;
  std::uint8_t seq_ = 0;
  std::array<Stream, kStreamCount> streams_{};
  std::array<std::uint8_t, 2048> rx_{};
  std::array<std::uint8_t, drivers::mavlink::kMaxFrameBytes> tx_{};
  std::array<Text, kTextQueue> texts_{};
  std::size_t text_head_ = 0, text_count_ = 0;
  bool link_alive_ = false;
  hal::TimeNs last_gcs_heartbeat_ = 0;
  bool seen_flight_ = false;
  bool last_armed_ = false;                                  // as last heard: a change sends the
  control::FlightPhase last_phase_ = control::FlightPhase{};  // heartbeat and landed state at once
  control::FailsafeAction last_latched_ = control::FailsafeAction::none;
  std::uint32_t last_reasons_ = 0;
  std::uint32_t last_refusals_ = 0;
  std::array<bool, estimation::fusion::kSourceCount> source_active_{};  // as last told (STATUSTEXT on a change)
  hal::TimeNs boot_ = -1;  // the first step's time: time_boot_ms counts from it
  std::uint16_t text_id_ = 0;
  GroundLinkCounters c_;
  std::array<std::uint16_t, kUnframedSender + 1> sender_datagrams_{};  // this step's, by sender
  std::array<std::uint64_t, kUnframedSender + 1> rate_limited_{};      // since start, by sender
  hal::TimeNs now_ = 0;  // this step's time
  hal::TimeNs fix_denial_next_ = 0;  // the next refused fix reported not before
  // The command whose COMMAND_ACK waits for the flight's answer.
  struct PendingCommand {
    bool active = false;
    std::uint16_t command = 0;
    std::uint8_t sys = 0, comp = 0;
    GroundCommand gc = GroundCommand::land;
    hal::TimeNs deadline = 0;
  } pending_;

  // The mission protocol. active_: the vehicle's mission as items (what a
  // download returns); staging_: an upload being assembled, and
  // staging_mission_ the Mission built from it, handed to the flight.
  std::vector<drivers::mavlink::MissionItemInt> active_, staging_;
  std::vector<std::uint16_t> active_wp_item_, staging_wp_item_;  // waypoint -> its item's seq
  std::size_t active_count_ = 0, active_waypoints_ = 0;
  control::Mission staging_mission_;
  std::optional<control::PlanBuilder> builder_;
  control::MissionLimits limits_;
  Xfer xfer_ = Xfer::idle;
  bool clearing_ = false;  // the hand-over is a MISSION_CLEAR_ALL
  bool revisit_ = false;   // the hand-over is a revisit's mission: its COMMAND_ACK follows it
  std::int64_t revisit_id_ = 0;
  std::uint8_t revisit_sys_ = 0, revisit_comp_ = 0;
  RevisitPlanner* planner_ = nullptr;
  std::uint8_t peer_sys_ = 0, peer_comp_ = 0;
  std::uint16_t xfer_count_ = 0, xfer_next_ = 0;
  hal::TimeNs xfer_deadline_ = 0;
  int xfer_retries_ = 0;
  // The last finished upload's answer, repeated if the ground station sends its last item again.
  std::uint8_t last_ack_sys_ = 0, last_ack_comp_ = 0, last_ack_result_ = 0;
  std::uint16_t last_ack_count_ = 0;
  bool have_last_ack_ = false;
  static constexpr std::size_t kCapturedQueue = 8;
  std::array<CapturedImage, kCapturedQueue> captured_{};  // CAMERA_IMAGE_CAPTURED to send
  std::size_t captured_count_ = 0;
  std::array<std::uint16_t, 8> reached_{};  // MISSION_ITEM_REACHED to send
  std::size_t reached_count_ = 0;
  bool mission_current_now_ = false;  // a MISSION_SET_CURRENT is answered with MISSION_CURRENT at once
  // The parameter protocol: params_ is cfg_.parameters, then one SR_* per
  // stream (first_rate_param_ is the first); a list request sends them all
  // from param_next_ on at param_period_; single answers (a read, a set) wait
  // in param_answers_ for the next step.
  std::vector<LinkParameter> params_;
  std::size_t first_rate_param_ = 0;
  bool param_listing_ = false;
  std::size_t param_next_ = 0;
  hal::TimeNs param_period_ = 0, param_due_ = 0;
  std::array<std::uint16_t, 8> param_answers_{};
  std::size_t param_answer_count_ = 0;
  // TIMESYNC: each answering system's clock to ours (ns), from its answers to
  // our requests; a fix uses its own sender's (a tracker station and a
  // ground station may run different clocks).
  struct ClockOffset {
    std::uint8_t system = 0;
    bool valid = false;
    hal::TimeNs offset = 0;
  };
  std::array<ClockOffset, 4> offsets_{};
  hal::TimeNs next_timesync_ = 0;
};

}  // namespace firmware
