#pragma once
// The downward uEye camera through hal::VideoDevice: opens and configures it
// (8-bit grey 752x480, frame rate, manual exposure and gain), streams, and
// hands frames to one consumer without copying: a FrameHandle is a view onto
// the driver's mapped buffer, and releasing it (or destroying it) gives the
// buffer back to the ring.
//
// It keeps exposure on target from each frame's mean brightness (a device
// without an exposure control, such as the kernel's vivid, is run on gain
// alone and one without gain on exposure alone: counted once per opening as
// a fault and flagged on every frame), counts
// dropped frames from sequence gaps, and recovers from a stall: no frame for
// stall_periods frame periods -> the stream is restarted (STREAMOFF/ON); still
// nothing after as long again, or the device gone -> every handed-out frame
// is waited for, the device is closed and reopened (retried every
// reopen_period while it is absent).
//
// Threads: the driver runs in step(wait) (the one driver shape of
// drivers/README.md: its own DriverThread via start()/stop(), or the caller's
// loop with step(0) in lockstep); exactly one consumer thread calls take_frame() and
// releases handles. The hand-over both ways is lock-free SPSC rings. Every
// handle must be released before the camera is destroyed.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "drivers/driver_status.hpp"
#include "drivers/driver_thread.hpp"
#include "drivers/ueye/exposure_control.hpp"
#include "hal/clock.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/video_device.hpp"

namespace drivers::ueye {

// The sample type: one frame, a view onto the driver's buffer.
struct FrameView {
  const std::uint8_t* data = nullptr;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride = 0;
  hal::TimeNs time = 0;       // capture time from the driver (monotonic)
  std::uint32_t sequence = 0;
  hal::TimeNs exposure = 0;   // the exposure the frame was taken with
  std::int32_t gain = 0;
  // false: the device has no such control, the value above is the one asked
  // for, not the one the sensor used
  bool exposure_controlled = true;
  bool gain_controlled = true;
  float mean_brightness = 0.0f;
  std::uint32_t buffer_index = 0;
  std::uint32_t generation = 0;  // which opening of the device the buffer belongs to
};

class UeyeCamera;

// A released frame on its way back to the driver thread.
struct BufferReturn {
  std::uint32_t buffer_index = 0;
  std::uint32_t generation = 0;
};

class FrameHandle {
 public:
  FrameHandle() = default;
  FrameHandle(FrameHandle&& o) noexcept : camera_(o.camera_), view_(o.view_) { o.camera_ = nullptr; }
  FrameHandle& operator=(FrameHandle&& o) noexcept;
  FrameHandle(const FrameHandle&) = delete;
  FrameHandle& operator=(const FrameHandle&) = delete;
  ~FrameHandle() { release(); }

  explicit operator bool() const noexcept { return camera_ != nullptr; }
  const FrameView& view() const noexcept { return view_; }
  const FrameView* operator->() const noexcept { return &view_; }
  // Gives the buffer back; the view must not be used afterwards.
  void release() noexcept;

 private:
  friend class UeyeCamera;
  FrameHandle(UeyeCamera* c, const FrameView& v) noexcept : camera_(c), view_(v) {}
  UeyeCamera* camera_ = nullptr;
  FrameView view_{};
};

struct CameraConfig {
  std::string device_path = "/dev/video0";
  std::uint32_t width = 752;
  std::uint32_t height = 480;
  double frame_rate_hz = 20.0;
  std::uint32_t buffer_count = 6;
  std::size_t ring_capacity = 4;  // frames waiting for the consumer (power of two)
  ExposureSetting initial{5 * hal::kNsPerMs, 0};
  bool auto_exposure = true;
  ExposureControlConfig exposure;
  std::uint32_t brightness_step = 8;  // sample every 8th pixel of every 8th row
  int stall_periods = 5;
  hal::TimeNs reopen_period = 500 * hal::kNsPerMs;
};

enum class CameraState : std::uint8_t { closed, streaming, draining };
const char* to_string(CameraState s) noexcept;

struct CameraCounters {
  std::atomic<std::uint64_t> frames{0};            // dequeued from the device
  std::atomic<std::uint64_t> frames_delivered{0};  // handed to the consumer
  std::atomic<std::uint64_t> dropped{0};           // sequence gaps
  std::atomic<std::uint64_t> corrupted{0};         // buffers flagged by the driver
  std::atomic<std::uint64_t> consumer_full{0};     // frames requeued because the consumer lagged
  std::atomic<std::uint64_t> stalls{0};
  std::atomic<std::uint64_t> stream_restarts{0};
  std::atomic<std::uint64_t> reopens{0};
  std::atomic<std::uint64_t> opens{0};
  std::atomic<std::uint64_t> open_failures{0};
  std::atomic<std::uint64_t> device_lost{0};
  std::atomic<std::uint64_t> exposure_changes{0};
  std::atomic<std::uint64_t> control_errors{0};
  std::atomic<std::uint64_t> no_exposure_control{0};  // openings of a device without one
  std::atomic<std::uint64_t> no_gain_control{0};
};

class UeyeCamera {
 public:
  static constexpr hal::TimeNs kPollSlice = 20 * hal::kNsPerMs;

  UeyeCamera(hal::VideoDevice& device, hal::Clock& clock, CameraConfig config);
  ~UeyeCamera();
  UeyeCamera(const UeyeCamera&) = delete;
  UeyeCamera& operator=(const UeyeCamera&) = delete;

  // Driver side: one pass of the state machine, blocking at most `wait`.
  void step(hal::TimeNs wait);
  // Its own thread: step(kPollSlice) until stop().
  void start() { thread_.start([this] { step(kPollSlice); }, "camera driver"); }
  void stop() { thread_.stop(); }
  bool running() const noexcept { return thread_.running(); }

  // Consumer side: the oldest waiting frame, if any.
  std::optional<FrameHandle> take_frame() noexcept;

  CameraState state() const noexcept { return state_.load(std::memory_order_acquire); }
  ExposureSetting exposure() const noexcept {
    return {exposure_ns_.load(std::memory_order_relaxed), gain_.load(std::memory_order_relaxed)};
  }
  const CameraCounters& counters() const noexcept { return counters_; }
  // The common snapshot (any thread): published = frames delivered.
  DriverStatus driver_status() const noexcept;
  hal::VideoError last_error() const noexcept { return last_error_.load(std::memory_order_relaxed); }
  const CameraConfig& config() const noexcept { return config_; }
  // What the device opened last offers (driver thread's view, relaxed).
  bool exposure_controlled() const noexcept { return has_exposure_.load(std::memory_order_relaxed); }
  bool gain_controlled() const noexcept { return has_gain_.load(std::memory_order_relaxed); }

 private:
  friend class FrameHandle;
  void give_back(const FrameView& v) noexcept;
  void process_returns() noexcept;
  bool open_and_configure() noexcept;
  void handle_frame(const hal::VideoFrame& f) noexcept;
  void begin_reopen() noexcept;
  void set_state(CameraState s) noexcept { state_.store(s, std::memory_order_release); }

  hal::VideoDevice& device_;
  hal::Clock& clock_;
  CameraConfig config_;
  hal::SpscRing<FrameView> out_;
  hal::SpscRing<BufferReturn> returns_;
  CameraCounters counters_;
  std::atomic<CameraState> state_{CameraState::closed};
  std::atomic<hal::TimeNs> exposure_ns_{0};
  std::atomic<std::int32_t> gain_{0};
  alignas(8) std::atomic<hal::TimeNs> last_frame_ns_{0};
  RateMeter rate_;
  std::atomic<hal::VideoError> last_error_{hal::VideoError::ok};
  ExposureSetting setting_{};
  std::atomic<bool> has_exposure_{true};
  std::atomic<bool> has_gain_{true};
  ExposureControlConfig control_;  // config_.exposure narrowed to the device's controls
  hal::TimeNs period_ = 50 * hal::kNsPerMs;
  hal::TimeNs last_frame_ = 0;
  hal::TimeNs next_open_ = 0;
  int stall_level_ = 0;
  std::uint32_t generation_ = 0;
  std::uint32_t outstanding_ = 0;  // frames handed out (ring or consumer) not yet back
  DriverThread thread_;  // last: joined before the rest goes
};

}  // namespace drivers::ueye
