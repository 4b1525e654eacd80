#pragma once
// An emulated V4L2 camera behind hal::posix::VideoSyscalls: the real V4L2
// backend opens it by path and drives it with the kernel's own ioctls and
// structs, so the same backend and driver code run on the vehicle and here.
//
// It follows the V4L2 API as videobuf2 drivers implement it:
// - VIDIOC_QUERYCAP: video capture + streaming, V4L2_CAP_DEVICE_CAPS;
// - VIDIOC_S_FMT/G_FMT: only V4L2_PIX_FMT_GREY; other formats and sizes are
//   adjusted (never refused), sizes clamped to the sensor (752x480) and the
//   width rounded down to a multiple of 4; EBUSY while buffers exist;
// - VIDIOC_G_PARM/S_PARM: timeperframe, clamped to 1..87 fps;
// - VIDIOC_S_CTRL/G_CTRL: exposure_auto (menu), exposure_absolute (1..10000,
//   100 us units), gain (0..100); EINVAL for an unknown id, ERANGE out of range;
// - VIDIOC_REQBUFS (MMAP only, 2..8 buffers, EBUSY while streaming or while a
//   buffer is mapped, 0 frees), VIDIOC_QUERYBUF, mmap/munmap at the buffer's
//   offset, VIDIOC_QBUF (EINVAL if already queued), VIDIOC_DQBUF (EAGAIN
//   when no frame is done on a non-blocking fd, EINVAL when not streaming),
//   VIDIOC_STREAMON/STREAMOFF (STREAMOFF returns every buffer to the caller);
// - after a disconnect every call on an old fd fails with ENODEV and poll
//   reports POLLERR | POLLHUP; mapped buffers stay valid until munmap; open
//   fails with ENOENT until the device is plugged in again.
//
// Frames are made lazily from the clock: every frame period a capture takes
// the oldest queued buffer, fills it from the frame source and stamps it
// (monotonic, capture time). With no queued buffer the frame is lost but the
// sequence number still counts it, as real drivers do. poll() waits on the
// clock (a virtual clock is moved forward, lockstep).
//
// Faults: stall (no captures), lose the next n frames, deliver the next n
// frames late (their stamp stays the capture time), corrupt the next n frames
// (V4L2_BUF_FLAG_ERROR), disconnect/reconnect.
//
// A device without exposure controls (as the kernel's vivid driver, which
// offers gain only): set_exposure_controls(false) makes both exposure ids
// unknown (EINVAL) and the sensor keeps the exposure it had.
#include <linux/videodev2.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "hal/clock.hpp"
#include "hal/posix/video/video_syscalls.hpp"

namespace hal::sim::emulators::camera {

// What the sensor sees: fill `image` (height rows of `stride` bytes, 8-bit
// grey) for the frame captured at `time` with the given exposure and gain.
struct CaptureSettings {
  TimeNs time = 0;
  std::uint32_t sequence = 0;
  TimeNs exposure = 0;
  std::int32_t gain = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride = 0;
};
using FrameSource = std::function<void(const CaptureSettings&, std::span<std::uint8_t> image)>;

// A flat scene of the given radiance: pixel = radiance * exposure[ms] *
// (1 + gain / 50), clipped to 255, with a small fixed texture.
FrameSource uniform_scene(double radiance_per_ms);

struct CameraEmulatorCounters {
  std::uint64_t captures = 0;      // frames the sensor took (sequence numbers used)
  std::uint64_t delivered = 0;     // frames placed in a buffer
  std::uint64_t no_buffer = 0;     // frames lost for want of a queued buffer
  std::uint64_t lost = 0;          // frames lost by the lose fault
  std::uint64_t ioctls = 0;
};

class V4l2CameraEmulator final : public hal::posix::VideoSyscalls {
 public:
  static constexpr std::uint32_t kSensorWidth = 752;
  static constexpr std::uint32_t kSensorHeight = 480;

  V4l2CameraEmulator(Clock& clock, std::string path, FrameSource source);
  ~V4l2CameraEmulator() override;

  // Faults and state, from any thread.
  void set_stalled(bool on);
  void lose_frames(int n);
  void deliver_late(int n, TimeNs delay);
  void corrupt_frames(int n);
  void disconnect();
  void reconnect();
  void set_exposure_controls(bool present);
  CameraEmulatorCounters counters() const;
  // The ioctl requests seen, in order (for tests of the call sequence); the
  // first kMaxLog after the last clear.
  static constexpr std::size_t kMaxLog = 4096;
  std::vector<unsigned long> ioctl_log() const;
  void clear_ioctl_log();
  TimeNs exposure() const;
  std::int32_t gain() const;
  double frame_rate() const;  // from the current timeperframe
  int open_fds() const;
  int mapped_buffers() const;

  // VideoSyscalls
  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(void* addr, std::size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* addr, std::size_t length) override;
  int poll(pollfd* fds, nfds_t n, int timeout_ms) override;

 private:
  struct Buffer {
    std::shared_ptr<std::vector<std::uint8_t>> memory;
    bool queued = false;
    bool done = false;
    int maps = 0;
    v4l2_buffer info{};
    TimeNs available_at = 0;
  };
  struct Fd {
    bool nonblocking = false;
    std::uint64_t generation = 0;
  };
  int ioctl_locked(int fd, unsigned long request, void* arg);
  void capture_until_locked(TimeNs now);
  TimeNs period_locked() const;
  bool frame_ready_locked(TimeNs now) const;
  TimeNs next_event_locked() const;
  void free_buffers_locked();

  Clock& clock_;
  const std::string path_;
  FrameSource source_;
  mutable std::mutex mu_;
  bool present_ = true;
  std::uint64_t generation_ = 1;
  std::map<int, Fd> fds_;
  int next_fd_ = 3;
  int owner_fd_ = -1;  // the fd that allocated the buffers
  // format and parameters
  std::uint32_t width_ = kSensorWidth;
  std::uint32_t height_ = kSensorHeight;
  v4l2_fract timeperframe_{1, 20};
  std::int32_t exposure_auto_ = V4L2_EXPOSURE_APERTURE_PRIORITY;
  std::int32_t exposure_units_ = 100;  // 10 ms
  std::int32_t gain_ = 0;
  bool exposure_controls_ = true;
  // buffers and stream
  std::vector<Buffer> buffers_;
  std::deque<std::uint32_t> queued_;
  std::deque<std::uint32_t> done_;
  std::map<const void*, std::shared_ptr<std::vector<std::uint8_t>>> mappings_;
  bool streaming_ = false;
  std::uint32_t sequence_ = 0;
  TimeNs next_capture_ = 0;
  // faults
  bool stalled_ = false;
  int lose_ = 0;
  int late_ = 0;
  TimeNs late_by_ = 0;
  int corrupt_ = 0;
  CameraEmulatorCounters counters_;
  std::vector<unsigned long> log_;
};

}  // namespace hal::sim::emulators::camera
