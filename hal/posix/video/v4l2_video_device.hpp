#pragma once
// hal::VideoDevice over V4L2 (video capture, mmap streaming I/O):
//   open (O_RDWR | O_NONBLOCK) -> VIDIOC_QUERYCAP (capture + streaming)
//   VIDIOC_S_FMT V4L2_PIX_FMT_GREY, checked against what the driver returns
//   VIDIOC_G_PARM / S_PARM timeperframe (needs V4L2_CAP_TIMEPERFRAME)
//   VIDIOC_S_CTRL exposure_auto = manual, exposure_absolute [100 us], gain
//   VIDIOC_REQBUFS -> VIDIOC_QUERYBUF + mmap each -> VIDIOC_QBUF each -> STREAMON
//   VIDIOC_DQBUF (EAGAIN -> poll with the timeout) ... VIDIOC_QBUF on release
//   STREAMOFF -> munmap -> REQBUFS 0 -> close
// Frame times come from the buffer (the driver's monotonic stamp); gaps in
// the sequence numbers are counted as dropped frames. ENODEV anywhere means
// the device is gone: the caller closes and reopens. Errors name the device
// path and the failed call with its errno text ("/dev/video0: VIDIOC_DQBUF:
// No such device"); last_errno() keeps the number.
#include <array>
#include <string>

#include "hal/posix/video/video_syscalls.hpp"
#include "hal/video_device.hpp"

namespace hal::posix {

class V4l2VideoDevice final : public VideoDevice {
 public:
  explicit V4l2VideoDevice(VideoSyscalls& sys = system_video_syscalls()) noexcept : sys_(sys) {}
  ~V4l2VideoDevice() override { close(); }
  V4l2VideoDevice(const V4l2VideoDevice&) = delete;
  V4l2VideoDevice& operator=(const V4l2VideoDevice&) = delete;

  kit::Status open(std::string_view path) override;
  void close() noexcept override;
  bool is_open() const noexcept override { return fd_ >= 0; }
  kit::Status set_format(std::uint32_t width, std::uint32_t height, VideoFormat& actual) override;
  kit::Status set_frame_rate(double hz, double& actual_hz) override;
  kit::Status set_exposure(TimeNs exposure) override;
  kit::Status set_gain(std::int32_t gain) override;
  kit::Status start_streaming(std::uint32_t buffer_count) override;
  kit::Status restart_streaming() override;
  kit::Status stop_streaming() override;
  kit::Result<bool> dequeue(VideoFrame& out, TimeNs timeout) override;
  kit::Status release(std::uint32_t buffer_index) override;
  bool streaming() const noexcept override { return streaming_; }
  std::uint32_t buffer_count() const noexcept override { return count_; }
  std::uint32_t buffers_held() const noexcept override;
  std::uint64_t dropped_frames() const noexcept override { return dropped_; }

  int last_errno() const noexcept { return last_errno_; }
  const std::string& card() const noexcept { return card_; }

 private:
  enum class Owner : std::uint8_t { none, device, caller };
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
    Owner owner = Owner::none;
  };
  // The error of a failed system call `what` (errno kept in last_errno_;
  // ENODEV/ENXIO mark the device gone).
  kit::Error fail(const char* what, int err) noexcept;
  kit::Error errno_error(kit::Errc code, const char* what, int err) noexcept;
  kit::Error error(kit::Errc code, const char* reason) const noexcept;
  kit::Status set_control(std::uint32_t id, std::int32_t value) noexcept;
  kit::Status queue(std::uint32_t index) noexcept;
  void unmap_all() noexcept;

  VideoSyscalls& sys_;
  int fd_ = -1;
  int last_errno_ = 0;
  bool streaming_ = false;
  bool gone_ = false;
  std::string card_;
  std::string path_;  // the one opened last: errors name it
  VideoFormat format_{};
  std::array<Buffer, kMaxBuffers> buffers_{};
  std::uint32_t count_ = 0;
  bool have_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace hal::posix
