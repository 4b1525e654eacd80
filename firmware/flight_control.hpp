#pragma once
// The control loop's body, the same in every world (the vehicle, the
// hardware-in-the-loop simulation): each cycle it reads the latest estimate
// and what the ARM7 last reported (through the AscTec link), runs the mission
// executive and the low-level commander (motor start/stop sequences, the
// pilot's switch), and hands the resulting CTRL_INPUT to the link.
//
// Threads: step() runs on the control loop only. request() may be called
// from any thread (wait-free); status() and pop_event() from one other
// thread (the main thread). load() only before the loop runs, or while the
// executive is not armed and the loop is stopped. step() neither allocates
// nor locks nor blocks (tests/firmware/flight_control_test.cpp).
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "control/mission/mission_executive.hpp"
#include "control/position/low_level_commander.hpp"
#include "drivers/asctec/asctec_link.hpp"
#include "hal/msg/autopilot.hpp"
#include "hal/rate_executive.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/triple_buffer.hpp"

namespace firmware {

struct FlightControlSources {
  hal::TripleBuffer<msg::VehicleEstimate>* estimate = nullptr;  // from the estimation loop
  hal::SpscRing<msg::FlightStateSample>* flight_state = nullptr;  // LL_STATUS
  hal::SpscRing<msg::BatteryVoltageSample>* battery = nullptr;
};

enum class FlightRequest : std::uint8_t {
  none,
  start,   // arm and fly the loaded mission (refused with a reason unless the preflight passes)
  land,    // land where the vehicle is (or disarm on the floor)
  resume,  // after the pilot handed back: go on with the mission
  set_current,  // fly to the waypoint given with request_waypoint() (refused with a reason when it cannot)
  hold,    // brake and hold where it is (taking off or on a mission leg) until resume
  // The ground station's buttons (control/mission/mission_executive.hpp):
  arm,          // arm and idle on the floor (the preflight may refuse it); disarms itself if nothing follows
  take_off,      // from the armed idle: climb to request_takeoff()'s height and hold there
  disarm,       // on the floor; refused in the air
  force_disarm,  // also in the air: the motors stop (MAVLink's param2 21196)
};

// The control loop's answer to one request(): which one (its ticket), whether
// it was done, and if not why (the text is FlightStatus::refusal).
struct RequestAnswer {
  std::uint32_t ticket = 0;  // 0: nothing answered yet
  bool ok = false;
  control::Refusal why = control::Refusal::none;
};

// A mission handed over from another thread (the ground link's upload).
enum class MissionHandover : std::uint8_t {
  idle,      // nothing offered
  offered,   // the control loop has not taken it yet
  accepted,  // the executive took it (or the clear)
  refused,   // the executive is flying (or it did not fit): nothing changed
};
const char* to_string(FlightRequest r);

// What the main thread sees of the control loop.
struct FlightStatus {
  hal::TimeNs t = 0;
  control::FlightPhase phase = control::FlightPhase::idle;
  control::MotorState motors = control::MotorState::off;
  control::FailsafeAction latched = control::FailsafeAction::none;
  std::uint32_t latched_reasons = 0;
  int waypoint = -1;
  bool armed = false;           // the executive flies a mission (started, not disarmed)
  bool link_alive = false;      // the ARM7 answers
  bool motors_running = false;  // as the ARM7 last reported
  bool serial_enabled = false;  // the pilot's switch
  bool position_valid = false;
  double x = 0, y = 0, z = 0;
  double battery_v = 0;  // the last battery sample [V] (0: none yet)
  // The executive's reference (setpoint position and yaw) this cycle.
  double ref_x = 0, ref_y = 0, ref_z = 0, ref_yaw = 0;
  std::uint64_t cycles = 0;
  std::uint64_t cycles_position_valid = 0;  // cycles that read a valid position estimate
  std::uint64_t commands_sent = 0;
  std::uint64_t commands_dropped = 0;  // the link's queue was full
  // The last refused request and why (empty: none).
  FlightRequest refused = FlightRequest::none;
  std::array<char, 192> refusal{};
  std::uint32_t refusals = 0;  // increments with each refusal, so a reader sees a new one
  // Safe to end the process: the executive flies nothing, and the commander
  // holds no motors of ours (never started, or stopped with the ARM7's
  // confirmation), or the ARM7 does not answer at all (then its own failsafe
  // flies). Motors that run while the commander is Off are the safety
  // pilot's: nothing of ours flies them, and ending the process changes nothing.
  bool safe_to_exit() const {
    const bool ours = motors != control::MotorState::off && motors != control::MotorState::start_failed;
    return !armed && (!ours || !link_alive);
  }
};

class FlightControl {
 public:
  // `scale`: the vehicle description's command scaling (the link's own).
  FlightControl(const control::ExecutiveConfig& executive, const control::LowLevelCommanderConfig& commander,
                FlightControlSources sources, drivers::asctec::AsctecLink& link,
                const drivers::asctec::CommandScale& scale);

  // Validates and keeps the mission: empty, or the reason naming the item and field.
  hal::kit::Status load(const control::Mission& mission) { return exec_.load(mission); }

  // Returns the request's ticket: answer() says when the loop has taken it
  // (a request not yet taken is replaced by the next one, whose ticket is
  // then the one answered).
  std::uint32_t request(FlightRequest r) noexcept {
    const std::uint32_t t = next_ticket_.fetch_add(1, std::memory_order_relaxed) + 1;
    request_.store((static_cast<std::uint64_t>(t) << 8) | static_cast<std::uint8_t>(r), std::memory_order_release);
    return t;
  }
  // SetCurrent with its waypoint index (any thread, wait-free).
  std::uint32_t request_waypoint(int waypoint) noexcept {
    waypoint_request_.store(waypoint, std::memory_order_relaxed);
    return request(FlightRequest::set_current);
  }
  // TakeOff to `height` [m] (NaN: the mission's, or the executive's default).
  std::uint32_t request_takeoff(double height) noexcept {
    takeoff_height_.store(height, std::memory_order_relaxed);
    return request(FlightRequest::take_off);
  }
  // The last request the loop took, and its outcome (any thread, wait-free).
  RequestAnswer answer() const noexcept {
    const std::uint64_t a = answer_.load(std::memory_order_acquire);
    return {static_cast<std::uint32_t>(a >> 16), ((a >> 8) & 0xFF) != 0, static_cast<control::Refusal>(a & 0xFF)};
  }

  // The mission hand-over (one other thread, wait-free). offer_mission():
  // the next step() adopts *m (validated against mission_limits(); nullptr
  // clears the mission) without allocating; *m must stay untouched until
  // mission_handover() says kAccepted or kRefused (reading that answer
  // returns it to kIdle). False while an offer is pending.
  control::MissionLimits mission_limits() const { return exec_.limits(); }
  bool offer_mission(const control::Mission* m) noexcept;
  MissionHandover mission_handover() noexcept;

  // The devices the preflight requires, by bit (firmware/device_watch.hpp's
  // missing_mask()): a start is refused while any is set, naming them. The
  // names (static strings) are given once, before the loop runs.
  void set_device_names(const std::array<const char*, 8>& names) noexcept { device_names_ = names; }
  void set_missing_devices(std::uint32_t mask) noexcept { missing_devices_.store(mask, std::memory_order_release); }
  // The base-station link as a failsafe input (any thread, wait-free). Until
  // use_base_link() the base-link rule cannot fire (no ground link in this
  // image). After it, the rule reads the time of the last ground-station
  // heartbeat given to base_heartbeat() (on the loop's clock; none yet: lost,
  // so a start is refused until the ground station is heard): in flight it
  // warns, holds, then lands (control/failsafe/failsafe.hpp).
  void use_base_link() noexcept { base_link_.store(true, std::memory_order_release); }
  void base_heartbeat(hal::TimeNs t) noexcept { base_last_.store(t, std::memory_order_release); }
  void step(const hal::Tick& tick);

  // The main thread's side.
  const FlightStatus& status() noexcept { return status_.read(); }
  bool pop_event(control::MissionEvent& e) { return exec_.pop_event(e); }

  // The control thread's side (or after the loop stopped).
  const control::MissionExecutive& executive() const noexcept { return exec_; }
  const control::LowLevelCommander& commander() const noexcept { return commander_; }

 private:
  void handle_request(hal::TimeNs now);
  bool devices_missing(FlightRequest r);
  void take_mission();

  control::MissionExecutive exec_;
  control::LowLevelCommander commander_;
  FlightControlSources in_;
  drivers::asctec::AsctecLink& link_;
  drivers::asctec::CommandScale scale_;
  std::atomic<std::uint64_t> request_{0};  // ticket << 8 | FlightRequest
  std::atomic<std::uint32_t> next_ticket_{0};
  std::atomic<std::uint64_t> answer_{0};   // ticket << 16 | ok << 8 | Refusal
  std::atomic<int> waypoint_request_{-1};
  std::atomic<double> takeoff_height_{0};
  std::atomic<std::uint8_t> handover_{0};   // MissionHandover
  const control::Mission* offered_ = nullptr;  // written before handover_ becomes kOffered
  std::atomic<std::uint32_t> missing_devices_{0};
  std::atomic<bool> base_link_{false};
  std::atomic<hal::TimeNs> base_last_{0};
  std::array<const char*, 8> device_names_{};
  hal::TripleBuffer<FlightStatus> status_{FlightStatus{}};
  FlightStatus working_;  // the next status, built on the control thread
  msg::VehicleEstimate est_;
  control::HealthInputs health_;
  bool motors_running_ = false;
  bool have_flight_state_ = false;
  bool have_battery_ = false;  // a battery sample came (until then the status says 0: unknown)
};

}  // namespace firmware
