#pragma once
// The link to the AscTec low-level processor: polls it at a fixed rate with a
// packet mask, parses what comes back into SI samples (each with its
// measurement time) for the fusion loop, sends attitude/thrust commands and
// matches their acknowledgements, sends the emergency stop, and reports a dead
// link, the pilot's serial switch being off, CRC errors and everything else it
// drops, by reason. Recovers from a port that vanished.
//
// The one driver shape (drivers/README.md): step(wait) does one bounded pass
// (open when due; or send what is due: emergency stop, poll, command; check
// the ack and dead-link deadlines; one port read of at most `wait` and the
// frames it completes) and returns; the poll rate, ack timeout, dead-link
// time and reopen period are deadlines compared with clock.now(), never
// sleeps. On the vehicle start() runs step(kPollSlice) on a DriverThread
// (stop() returns within 100 ms); in lockstep the simulation advances its
// virtual clock, steps the emulator and calls step(0).
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "drivers/asctec/asctec_codec.hpp"
#include "drivers/driver_status.hpp"
#include "drivers/driver_thread.hpp"
#include "hal/clock.hpp"
#include "hal/msg/autopilot.hpp"
#include "hal/serial_port.hpp"
#include "hal/spsc_ring.hpp"

namespace drivers::asctec {

struct AsctecLinkConfig {
  std::string path = "/dev/ttyS0";
  std::uint32_t baud = 57600;
  double poll_rate_hz = 50.0;
  std::uint16_t fast_mask = kMaskImuCalcData;                        // every poll
  std::uint16_t slow_mask = kMaskLlStatus | kMaskRcData | kMaskCtrlOut;  // every slow_divider-th poll
  int slow_divider = 20;
  // Commands go out at most this often (the LL holds the last one). With
  // 40 Hz polls this keeps the LL's replies at 57600 baud near 80 % of the
  // line (drivers/README.md: the line budget).
  double command_rate_hz = 50.0;
  hal::TimeNs dead_after = 200 * hal::kNsPerMs;   // no valid frame for this long: link dead
  hal::TimeNs ack_timeout = 100 * hal::kNsPerMs;  // a command without an ack by then is lost
  hal::TimeNs reopen_period = 100 * hal::kNsPerMs;
  std::uint16_t serial_switch_threshold = 2048;   // channel 5 at or above: serial interface enabled
  CommandScale scale;
};

// Where the samples go; any may be null (not wanted).
struct AsctecSinks {
  hal::SpscRing<msg::AttitudeSample>* attitude = nullptr;
  hal::SpscRing<msg::ImuSample>* imu = nullptr;
  hal::SpscRing<msg::HeightSample>* height = nullptr;
  hal::SpscRing<msg::BatteryVoltageSample>* battery = nullptr;
  hal::SpscRing<msg::RcSample>* rc = nullptr;
  hal::SpscRing<msg::FlightStateSample>* flight_state = nullptr;
  hal::SpscRing<msg::ControlOutputSample>* ctrl_out = nullptr;
  hal::SpscRing<msg::ImuRawSample>* imu_raw = nullptr;
};

enum class AsctecLinkState : std::uint8_t { kStopped, kOpening, kAlive, kDead };
const char* to_string(AsctecLinkState s) noexcept;

enum class AsctecFault : std::uint8_t {
  kOpenFailed = 0,
  kDisconnected,
  kWriteFailed,
  kLinkDead,          // transitions alive -> dead
  kBadPayload,        // a known packet shorter than its fields
  kUnknownPacket,     // a descriptor we did not ask for
  kAckTimeout,        // a command that was never acknowledged
  kUnexpectedAck,     // an ack with no command outstanding
  kSerialDisabled,    // transitions to "channel-5 switch off"
  kCommandsRefused,   // commands sent while the serial switch is off
  kCommandDropped,    // command queue full (caller too fast)
  kRingFull,          // a sample dropped because its ring was full
  kCount
};
inline constexpr std::size_t kAsctecFaultCount = static_cast<std::size_t>(AsctecFault::kCount);
const char* to_string(AsctecFault f) noexcept;

struct AsctecLinkStatus {
  AsctecLinkState state = AsctecLinkState::kStopped;
  bool serial_enabled = false;  // as last reported by RC_DATA channel 5
  bool rc_seen = false;
  std::uint64_t polls = 0;
  std::uint64_t frames = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t acks = 0;
  std::uint64_t emergency_stops = 0;
  std::uint32_t connects = 0;
  std::uint8_t last_ack_byte = 0;
  std::array<std::uint32_t, kAsctecFaultCount> faults{};
  std::array<std::uint32_t, kAsctecErrorCount> codec_errors{};
  std::uint32_t fault(AsctecFault f) const noexcept { return faults[static_cast<std::size_t>(f)]; }
  std::uint32_t codec_error(AsctecError e) const noexcept { return codec_errors[static_cast<std::size_t>(e)]; }
};

class AsctecLink {
 public:
  static constexpr hal::TimeNs kPollSlice = 10 * hal::kNsPerMs;  // the thread's longest wait: command latency, stop()

  AsctecLink(hal::SerialPort& port, hal::Clock& clock, AsctecLinkConfig config, AsctecSinks sinks);
  ~AsctecLink();
  AsctecLink(const AsctecLink&) = delete;
  AsctecLink& operator=(const AsctecLink&) = delete;

  // One pass of the state machine, waiting at most `wait` (in the port's read,
  // never past the next poll, or before a reopen not due yet). step(0) never
  // waits: lockstep.
  void step(hal::TimeNs wait) noexcept;
  // Its own thread: step(kPollSlice) until stop().
  void start() { thread_.start([this] { step(kPollSlice); }, "asctec driver"); }
  // Joins the thread (within 100 ms) if there is one, closes the port, state kStopped.
  void stop() noexcept;
  bool running() const noexcept { return thread_.running(); }

  // From the control loop (one producer thread): queues a command, sent on the
  // link's next cycle. Wait-free; false if the queue is full.
  bool send_command(const AttitudeCommand& c) noexcept;
  // The same in device units, as they go on the wire (the motor start/stop
  // sticks are wire positions, whatever the scaling's signs).
  bool send_ctrl_input(const CtrlInput& c) noexcept;
  // From any thread: motors off. ">*>me" goes out at once and on the next
  // two poll cycles (it has no acknowledgement; LL_STATUS shows motors off).
  void emergency_stop() noexcept { estop_.store(true, std::memory_order_release); }

  // Safe from any thread.
  AsctecLinkStatus status() const noexcept;
  DriverStatus driver_status() const noexcept;

 private:
  void open_port(hal::TimeNs now) noexcept;
  void end_session() noexcept;  // close, reopen after reopen_period
  bool send_due(hal::TimeNs now) noexcept;  // false: the session ended
  void receive(const std::uint8_t* bytes, std::size_t n, hal::TimeNs t_read) noexcept;
  bool write(const std::uint8_t* data, std::size_t n) noexcept;
  void on_frame(const AsctecFrame& f, hal::TimeNs t) noexcept;
  template <typename T>
  void publish(hal::SpscRing<T>* ring, const T& v) noexcept {
    if (ring != nullptr && !ring->try_push(v)) count(AsctecFault::kRingFull);
  }
  void count(AsctecFault f) noexcept { faults_.count(f); }
  void sync_codec_counters() noexcept { codec_errors_.mirror(decoder_.error_counts()); }

  hal::SerialPort& port_;
  hal::Clock& clock_;
  const AsctecLinkConfig config_;
  const AsctecSinks sinks_;
  AsctecDecoder decoder_;
  hal::SpscRing<CtrlInput> commands_{8};
  hal::TimeNs byte_time_ns_ = 0;  // one byte (10 bits) at the baud rate
  hal::TimeNs poll_period_ = 0;

  // The session (driver thread only).
  bool open_ = false;
  hal::TimeNs next_open_ = 0;
  hal::TimeNs next_poll_ = 0;
  hal::TimeNs command_period_ = 0;
  hal::TimeNs next_command_ = 0;
  hal::TimeNs last_frame_ = 0;
  hal::TimeNs ack_deadline_ = 0;
  bool ack_pending_ = false;
  int estop_left_ = 0;
  std::uint64_t poll_index_ = 0;
  std::array<std::uint8_t, 512> rx_{};
  std::array<std::uint8_t, 32> tx_{};

  std::atomic<bool> estop_{false};
  std::atomic<AsctecLinkState> state_{AsctecLinkState::kStopped};
  std::atomic<bool> serial_enabled_{false};
  std::atomic<bool> rc_seen_{false};
  std::atomic<std::uint64_t> polls_{0};
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> commands_sent_{0};
  std::atomic<std::uint64_t> acks_{0};
  std::atomic<std::uint64_t> estops_sent_{0};
  std::atomic<std::uint32_t> connects_{0};
  std::atomic<std::uint8_t> last_ack_byte_{0};
  alignas(8) std::atomic<hal::TimeNs> last_frame_ns_{0};
  std::atomic<int> last_errno_{0};  // of the newest failed open, for the operator
  ReasonCounters<AsctecFault> faults_;
  ReasonCounters<AsctecError> codec_errors_;
  RateMeter rate_;
  DriverThread thread_;  // last: joined before the rest goes
};

}  // namespace drivers::asctec
