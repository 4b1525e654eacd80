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

#include "hal/time.hpp"

namespace hal {

enum class VideoError : std::uint8_t {
  ok = 0,
  no_device,          // nothing at that path (ENOENT, ENODEV, ENXIO on open)
  permission,
  busy,               // the device or its buffers are in use (EBUSY)
  not_capture_device, // no video capture or no streaming I/O
  format_rejected,    // the device would not give 8-bit grey at the requested size
  rate_rejected,
  control_rejected,
  not_open,
  not_streaming,
  invalid_buffer,     // release() of a buffer the caller does not hold
  timeout,            // no frame within the timeout
  device_gone,        // the device vanished (ENODEV) while open
  io,
};

constexpr std::string_view to_string(VideoError e) noexcept {
  switch (e) {
    case VideoError::ok: return "ok";
    case VideoError::no_device: return "no_device";
    case VideoError::permission: return "permission";
    case VideoError::busy: return "busy";
    case VideoError::not_capture_device: return "not_capture_device";
    case VideoError::format_rejected: return "format_rejected";
    case VideoError::rate_rejected: return "rate_rejected";
    case VideoError::control_rejected: return "control_rejected";
    case VideoError::not_open: return "not_open";
    case VideoError::not_streaming: return "not_streaming";
    case VideoError::invalid_buffer: return "invalid_buffer";
    case VideoError::timeout: return "timeout";
    case VideoError::device_gone: return "device_gone";
    case VideoError::io: return "io";
  }
  return "?";
}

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
  virtual VideoError open(std::string_view path) = 0;
  virtual void close() noexcept = 0;
  virtual bool is_open() const noexcept = 0;
  // 8-bit grey at width x height; actual is what the device settled on.
  virtual VideoError set_format(std::uint32_t width, std::uint32_t height, VideoFormat& actual) = 0;
  virtual VideoError set_frame_rate(double hz, double& actual_hz) = 0;
  // Manual exposure time and analogue gain (device units).
  virtual VideoError set_exposure(TimeNs exposure) = 0;
  virtual VideoError set_gain(std::int32_t gain) = 0;
  // Allocates, maps and queues a ring of buffers, then starts the stream.
  virtual VideoError start_streaming(std::uint32_t buffer_count) = 0;
  // Stops and restarts the stream keeping the mapped ring; buffers the
  // caller holds stay held. The sequence tracking starts afresh.
  virtual VideoError restart_streaming() = 0;
  // Stops the stream and frees the ring (busy while the caller holds frames).
  virtual VideoError stop_streaming() = 0;
  virtual VideoError dequeue(VideoFrame& out, TimeNs timeout) = 0;
  virtual VideoError release(std::uint32_t buffer_index) = 0;
  virtual bool streaming() const noexcept = 0;
  virtual std::uint32_t buffer_count() const noexcept = 0;
  virtual std::uint32_t buffers_held() const noexcept = 0;
  // Frames lost according to the sequence numbers, since open().
  virtual std::uint64_t dropped_frames() const noexcept = 0;
};

}  // namespace hal
