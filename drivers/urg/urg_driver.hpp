#pragma once
// The URG-04LX-UG01 driver: a small state machine over hal::SerialPort that
// brings the scanner up (SCIP2.0, VV/PP/II with the model's parameters
// checked, BM laser on, continuous MD), publishes every scan into a
// hal::SpscRing, keeps the sensor clock mapped onto the host clock, and
// recovers when the device disappears, stalls or stops. Runs on its own
// thread; stop() returns within 100 ms.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "drivers/urg/scan_clock.hpp"
#include "drivers/urg/scip_codec.hpp"
#include "hal/clock.hpp"
#include "hal/msg/laser_scan.hpp"
#include "hal/serial_port.hpp"
#include "hal/spsc_ring.hpp"

namespace drivers::urg {

struct StepRange {
  std::uint16_t first = 0;
  std::uint16_t last = 0;  // inclusive; first > last: empty
  bool contains(int step) const noexcept { return step >= first && step <= last; }
};

// What PP must report; anything else is another device (or a broken one).
struct UrgModel {
  std::string model_prefix = "URG-04LX-UG01";
  int dmin_mm = 20;
  int dmax_mm = 5600;
  int ares = 1024;  // steps per revolution
  int amin = 44;
  int amax = 725;
  int afrt = 384;  // front step
  int scan_rpm = 600;
};

struct UrgDriverConfig {
  std::string path = "/dev/ttyACM0";
  std::uint32_t baud = 115200;  // CDC-ACM ignores it; a real UART would not
  UrgModel model;
  std::uint16_t first_step = 44;  // the scan requested with MD
  std::uint16_t last_step = 725;
  // The two mirror-deflected beam sectors (device steps; from the vehicle's configuration).
  StepRange mirror_a{44, 80};
  StepRange mirror_b{689, 725};
  hal::TimeNs reply_timeout = 300 * hal::kNsPerMs;  // a command's reply
  hal::TimeNs scan_timeout = 400 * hal::kNsPerMs;   // no scan for this long: stalled
  hal::TimeNs reopen_period = 100 * hal::kNsPerMs;  // between attempts to open the port
  hal::TimeNs model_retry_period = 1000 * hal::kNsPerMs;  // after a wrong model or laser fault
};

enum class UrgState : std::uint8_t { kStopped, kOpening, kHandshake, kStreaming, kWrongModel, kLaserFault };
const char* to_string(UrgState s) noexcept;

// Why the driver dropped a scan, a reply or the connection.
enum class UrgFault : std::uint8_t {
  kOpenFailed = 0,
  kDisconnected,     // the port reported the device gone
  kWriteFailed,
  kReplyTimeout,     // a command got no reply in time
  kScanStall,        // streaming, but no scan within scan_timeout
  kUnexpectedReply,  // a reply to another command, or a wrong echo
  kCommandRefused,   // a command answered with an error status
  kWrongModel,       // PP parameters differ from UrgModel
  kLaserMalfunction, // BM answered 01
  kDeviceStopped,    // MD status 21..49
  kHardwareError,    // MD status 50..97
  kBadScan,          // a scan reply with the wrong number of values or no timestamp
  kClockJump,        // sensor clock went backwards: clock mapping restarted
  kRingFull,         // the consumer is behind: scan dropped
  kCount
};
inline constexpr std::size_t kUrgFaultCount = static_cast<std::size_t>(UrgFault::kCount);
const char* to_string(UrgFault f) noexcept;

struct UrgStatus {
  UrgState state = UrgState::kStopped;
  std::uint64_t scans = 0;        // published
  std::uint32_t connects = 0;     // completed handshakes
  std::array<std::uint32_t, kUrgFaultCount> faults{};
  std::array<std::uint32_t, kScipErrorCount> codec_errors{};  // lines rejected by reason
  hal::TimeNs last_scan_ns = 0;
  hal::TimeNs clock_offset_ns = 0;
  double clock_drift_ppm = 0.0;
  std::uint32_t fault(UrgFault f) const noexcept { return faults[static_cast<std::size_t>(f)]; }
  std::uint32_t codec_error(ScipError e) const noexcept { return codec_errors[static_cast<std::size_t>(e)]; }
};

class UrgDriver {
 public:
  // port, clock and out must outlive the driver. clock should be the real
  // monotonic clock when port is a real tty (the port's timeouts are real time).
  UrgDriver(hal::SerialPort& port, hal::Clock& clock, UrgDriverConfig config, hal::SpscRing<msg::LaserScan>& out);
  ~UrgDriver();
  UrgDriver(const UrgDriver&) = delete;
  UrgDriver& operator=(const UrgDriver&) = delete;

  void start();
  // Asks the thread to stop and joins it (within 100 ms), closing the port.
  void stop();
  bool running() const noexcept { return thread_.joinable(); }
  // Safe from any thread.
  UrgStatus status() const noexcept;

 private:
  enum class Wait : std::uint8_t { kReply, kTimeout, kLost, kStop };
  void run() noexcept;
  bool handshake() noexcept;  // false: close and retry
  void stream() noexcept;
  bool send(std::string_view body) noexcept;
  // Waits for the reply whose echo is body; replies to other commands are
  // dropped (counted when count_others).
  Wait transact(std::string_view body, bool count_others) noexcept;
  Wait next_reply(hal::TimeNs deadline) noexcept;
  bool check_model(const ScipReply& pp) noexcept;
  void publish_scan(const ScipReply& r, hal::TimeNs arrival) noexcept;
  void count(UrgFault f) noexcept { faults_[static_cast<std::size_t>(f)].fetch_add(1, std::memory_order_relaxed); }
  void sync_codec_counters() noexcept;
  void sleep_interruptibly(hal::TimeNs duration) noexcept;

  hal::SerialPort& port_;
  hal::Clock& clock_;
  const UrgDriverConfig config_;
  hal::SpscRing<msg::LaserScan>& out_;
  ScipDecoder decoder_;
  ScanClock scan_clock_;
  msg::LaserScan scratch_;
  std::array<char, 32> md_command_{};
  std::size_t md_len_ = 0;
  std::array<std::uint32_t, msg::kMaxScanSteps> values_{};
  std::array<std::uint8_t, 512> rx_{};
  std::size_t rx_pos_ = 0;
  std::size_t rx_len_ = 0;
  hal::TimeNs rx_time_ = 0;
  std::uint64_t sequence_ = 0;
  bool lost_ = false;  // the port reported the device gone: do not talk to it

  std::atomic<bool> stop_{false};
  std::atomic<UrgState> state_{UrgState::kStopped};
  std::array<std::atomic<std::uint32_t>, kUrgFaultCount> faults_{};
  std::array<std::atomic<std::uint32_t>, kScipErrorCount> codec_errors_{};
  std::atomic<std::uint64_t> scans_{0};
  std::atomic<std::uint32_t> connects_{0};
  alignas(8) std::atomic<hal::TimeNs> last_scan_ns_{0};
  alignas(8) std::atomic<hal::TimeNs> clock_offset_ns_{0};
  std::atomic<float> clock_drift_ppm_{0.0f};
  std::thread thread_;
};

}  // namespace drivers::urg
