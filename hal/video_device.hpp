#pragma once
// A streaming camera as the drivers see it: 8-bit grey frames of a
// negotiated size, a frame rate, manual exposure and gain, and a fixed ring
// of driver buffers that frames are handed out in without copying.
//
// Ownership of a buffer: the device fills it, dequeue() hands it to the
// caller as a VideoFrame (a view onto the mapped buffer, valid until that
// buffer is released), release() gives it back to the device. Every frame
// must be released before stop_streaming() or close().
//
// Backend: V4L2 on the vehicle (hal/posix/video/v4l2_video_device.hpp); in
// simulation the same backend runs on an emulated V4L2 device
// (hal/sim/emulators/camera/).
#include <cstdint>
#include <string_view>

#include "hal/kit/result.hpp"
#include "hal/time.hpp"

namespace hal {

// Failures are hal::kit::Error (hal/kit/result.hpp) with these codes; when a
// system call failed, its errno is in the message (and in the backend's
// last_errno()):
//   not_found            nothing at that path (ENOENT, ENODEV, ENXIO on open)
//   unavailable          the device or its buffers are in use (EBUSY, a ring
//                        already mapped, frames still held at stop), or the
//                        device vanished (ENODEV) while open
//   invalid_argument     not a video capture device with streaming I/O; the
//                        format, frame rate or a control rejected (a control
//                        the device does not have, or a value out of its range);
//                        release() of a buffer the caller does not hold
//   failed_precondition  not open, or not streaming
//   io                   EACCES / EPERM and any other system error
// "No frame within the timeout" is the normal outcome of a capture loop, so
// dequeue() gives it as a value (false), not as an Error: a loop that waits
// for frames costs what it did with a one-byte error enum.
struct VideoFormat {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t bytes_per_line = 0;
  std::uint32_t image_size = 0;
};

struct VideoFrame {
  const std::uint8_t* data = nullptr;  // the mapped buffer; valid until release(buffer_index)
  std::uint32_t bytes_used = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride = 0;
  TimeNs timestamp = 0;          // the driver's capture time, monotonic ns
  std::uint32_t sequence = 0;    // the driver's frame counter
  std::uint32_t dropped_before = 0;  // frames missing from the sequence just before this one
  std::uint32_t buffer_index = 0;
  bool corrupted = false;        // the driver flagged the buffer (V4L2_BUF_FLAG_ERROR)
};

class VideoDevice {
 public:
  static constexpr std::uint32_t kMaxBuffers = 16;

  virtual ~VideoDevice() = default;
  virtual kit::Status open(std::string_view path) = 0;
  virtual void close() noexcept = 0;
  virtual bool is_open() const noexcept = 0;
  // 8-bit grey at width x height; actual is what the device settled on.
  virtual kit::Status set_format(std::uint32_t width, std::uint32_t height, VideoFormat& actual) = 0;
  virtual kit::Status set_frame_rate(double hz, double& actual_hz) = 0;
  // Manual exposure time and analogue gain (device units).
  virtual kit::Status set_exposure(TimeNs exposure) = 0;
  virtual kit::Status set_gain(std::int32_t gain) = 0;
  // Allocates, maps and queues a ring of buffers, then starts the stream.
  virtual kit::Status start_streaming(std::uint32_t buffer_count) = 0;
  // Stops and restarts the stream keeping the mapped ring; buffers the
  // caller holds stay held. The sequence tracking starts afresh.
  virtual kit::Status restart_streaming() = 0;
  // Stops the stream and frees the ring (unavailable while the caller holds frames).
  virtual kit::Status stop_streaming() = 0;
  // true with a frame in out, false when none came within the timeout.
  virtual kit::Result<bool> dequeue(VideoFrame& out, TimeNs timeout) = 0;
  virtual kit::Status release(std::uint32_t buffer_index) = 0;
  virtual bool streaming() const noexcept = 0;
  virtual std::uint32_t buffer_count() const noexcept = 0;
  virtual std::uint32_t buffers_held() const noexcept = 0;
  // Frames lost according to the sequence numbers, since open().
  virtual std::uint64_t dropped_frames() const noexcept = 0;
};

}  // namespace hal
