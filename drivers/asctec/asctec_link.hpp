#pragma once
// The link to the AscTec low-level processor: polls it at a fixed rate with a
// packet mask, parses what comes back into SI samples (each with its
// measurement time) for the fusion loop, sends attitude/thrust commands and
// matches their acknowledgements, sends the emergency stop, and reports a dead
// link, the pilot's serial switch being off, CRC errors and everything else it
// drops, by reason. Recovers from a port that vanished. Own thread; stop()
// returns within 100 ms.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "drivers/asctec/asctec_codec.hpp"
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
  int slow_divider = 5;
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
  AsctecLink(hal::SerialPort& port, hal::Clock& clock, AsctecLinkConfig config, AsctecSinks sinks);
  ~AsctecLink();
  AsctecLink(const AsctecLink&) = delete;
  AsctecLink& operator=(const AsctecLink&) = delete;

  void start();
  void stop();

  // From the control loop (one producer thread): queues a command, sent on the
  // link's next cycle. Wait-free; false if the queue is full.
  bool send_command(const AttitudeCommand& c) noexcept;
  // From any thread: motors off. ">*>me" goes out at once and on the next
  // two poll cycles (it has no acknowledgement; LL_STATUS shows motors off).
  void emergency_stop() noexcept { estop_.store(true, std::memory_order_release); }

  AsctecLinkStatus status() const noexcept;

 private:
  void run() noexcept;
  void session() noexcept;  // one open port, until it is lost or stop
  bool write(const std::uint8_t* data, std::size_t n) noexcept;
  void on_frame(const AsctecFrame& f, hal::TimeNs t) noexcept;
  template <typename T>
  void publish(hal::SpscRing<T>* ring, const T& v) noexcept {
    if (ring != nullptr && !ring->try_push(v)) count(AsctecFault::kRingFull);
  }
  void count(AsctecFault f) noexcept { faults_[static_cast<std::size_t>(f)].fetch_add(1, std::memory_order_relaxed); }
  void sync_codec_counters() noexcept;
  void sleep_interruptibly(hal::TimeNs d) noexcept;

  hal::SerialPort& port_;
  hal::Clock& clock_;
  const AsctecLinkConfig config_;
  const AsctecSinks sinks_;
  AsctecDecoder decoder_;
  hal::SpscRing<AttitudeCommand> commands_{8};
  hal::TimeNs byte_time_ns_ = 0;  // one byte (10 bits) at the baud rate

  std::atomic<bool> stop_{false};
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
  std::array<std::atomic<std::uint32_t>, kAsctecFaultCount> faults_{};
  std::array<std::atomic<std::uint32_t>, kAsctecErrorCount> codec_errors_{};
  std::thread thread_;
};

}  // namespace drivers::asctec
