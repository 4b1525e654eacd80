#pragma once
// The URG-04LX-UG01 driver: a small state machine over hal::SerialPort that
// brings the scanner up (SCIP2.0, VV/PP/II with the model's parameters
// checked, BM laser on, continuous MD), publishes every scan into a
// hal::SpscRing, keeps the sensor clock mapped onto the host clock, and
// recovers when the device disappears, stalls or stops.
//
// The one driver shape (drivers/README.md): step(wait) does one bounded piece
// of work (open when due, or one port read of at most `wait` and the replies
// it completes) and returns; every timeout, retry and reopen period is a
// deadline compared with clock.now(), never a sleep. On the vehicle start()
// runs step(kPollSlice) on a DriverThread (the port's read timeout paces it;
// stop() returns within 100 ms); in lockstep the simulation advances its
// virtual clock, steps the emulator and calls step(0).
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "drivers/driver_status.hpp"
#include "drivers/driver_thread.hpp"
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
  // The two mirror-deflected beam sectors (device steps): empty until set
  // from the vehicle description (firmware::urg_config).
  StepRange mirror_a{1, 0};
  StepRange mirror_b{1, 0};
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
  static constexpr hal::TimeNs kPollSlice = 20 * hal::kNsPerMs;  // the thread's read timeout: bounds stop()

  // port, clock and out must outlive the driver. clock should be the real
  // monotonic clock when port is a real tty (the port's timeouts are real time).
  UrgDriver(hal::SerialPort& port, hal::Clock& clock, UrgDriverConfig config, hal::SpscRing<msg::LaserScan>& out);
  ~UrgDriver();
  UrgDriver(const UrgDriver&) = delete;
  UrgDriver& operator=(const UrgDriver&) = delete;

  // One pass of the state machine, waiting at most `wait` (in the port's read,
  // or before a reopen that is not due yet). step(0) never waits: lockstep.
  void step(hal::TimeNs wait) noexcept;
  // Its own thread: step(kPollSlice) until stop().
  void start() { thread_.start([this] { step(kPollSlice); }, "urg driver"); }
  // Joins the thread (within 100 ms) if there is one, closes the port, state kStopped.
  void stop() noexcept;
  bool running() const noexcept { return thread_.running(); }
  // Safe from any thread.
  UrgStatus status() const noexcept;
  DriverStatus driver_status() const noexcept;

 private:
  enum class Phase : std::uint8_t { kClosed, kCommand, kStreaming };
  enum class Command : std::uint8_t { kQt, kScip2, kVv, kPp, kIi, kBm, kMd };
  std::string_view body_of(Command c) const noexcept;
  void open_port(hal::TimeNs now) noexcept;
  void begin(Command c) noexcept;          // sends c and waits for its reply
  void on_reply() noexcept;                // a reply completed by the decoder
  void on_command_reply(const ScipReply& r) noexcept;
  void on_stream_reply(const ScipReply& r) noexcept;
  void end_session() noexcept;             // QT if it can, close, reopen later
  bool send(std::string_view body) noexcept;
  bool check_model(const ScipReply& pp) noexcept;
  void publish_scan(const ScipReply& r, hal::TimeNs arrival) noexcept;
  void count(UrgFault f) noexcept { faults_.count(f); }
  void sync_codec_counters() noexcept { codec_errors_.mirror(decoder_.error_counts()); }
  bool refused(bool ok) noexcept;  // !ok: counts kCommandRefused and ends the session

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
  // A whole scan reply (2.1 kB for 682 steps) fits one read, so its arrival
  // time is when its last byte came, not when a small buffer got to it.
  std::array<std::uint8_t, 4096> rx_{};
  hal::TimeNs rx_time_ = 0;
  std::uint64_t sequence_ = 0;
  bool lost_ = false;  // the port reported the device gone: do not talk to it

  // The state machine (driver thread only).
  Phase phase_ = Phase::kClosed;
  Command command_ = Command::kQt;
  hal::TimeNs next_open_ = 0;         // kClosed: when to try the port again
  hal::TimeNs command_deadline_ = 0;  // kCommand: reply due by then
  hal::TimeNs last_scan_ = 0;         // kStreaming: a scan due by last_scan_ + scan_timeout

  std::atomic<UrgState> state_{UrgState::kStopped};
  ReasonCounters<UrgFault> faults_;
  ReasonCounters<ScipError> codec_errors_;
  std::atomic<std::uint64_t> scans_{0};
  std::atomic<std::uint32_t> connects_{0};
  alignas(8) std::atomic<hal::TimeNs> last_scan_ns_{0};
  std::atomic<int> last_errno_{0};  // of the newest failed open, for the operator
  alignas(8) std::atomic<hal::TimeNs> clock_offset_ns_{0};
  std::atomic<float> clock_drift_ppm_{0.0f};
  RateMeter rate_;
  DriverThread thread_;  // last: joined before the rest goes
};

}  // namespace drivers::urg
