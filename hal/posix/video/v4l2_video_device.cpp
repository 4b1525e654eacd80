#include "hal/posix/video/v4l2_video_device.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace hal::posix {

namespace {

class SystemVideoSyscalls final : public VideoSyscalls {
 public:
  int open(const char* path, int flags) override { return ::open(path, flags); }
  int close(int fd) override { return ::close(fd); }
  int ioctl(int fd, unsigned long request, void* arg) override {
    int r;
    do {
      r = ::ioctl(fd, request, arg);
    } while (r < 0 && errno == EINTR);
    return r;
  }
  void* mmap(void* addr, std::size_t length, int prot, int flags, int fd, off_t offset) override {
    return ::mmap(addr, length, prot, flags, fd, offset);
  }
  int munmap(void* addr, std::size_t length) override { return ::munmap(addr, length); }
  int poll(pollfd* fds, nfds_t n, int timeout_ms) override { return ::poll(fds, n, timeout_ms); }
};

int to_ms(TimeNs t) noexcept {
  if (t <= 0) return 0;
  const TimeNs ms = (t + kNsPerMs - 1) / kNsPerMs;
  return ms > 1'000'000'000 ? 1'000'000'000 : static_cast<int>(ms);
}

}  // namespace

VideoSyscalls& system_video_syscalls() noexcept {
  static SystemVideoSyscalls sys;
  return sys;
}

kit::Error V4l2VideoDevice::fail(const char* what, int err) noexcept {
  last_errno_ = err;
  kit::Errc code = kit::Errc::io;  // EACCES, EPERM and the rest
  switch (err) {
    case ENODEV:
    case ENXIO:
      gone_ = true;
      code = fd_ >= 0 ? kit::Errc::unavailable : kit::Errc::not_found;  // vanished while open, or never there
      break;
    case ENOENT: code = kit::Errc::not_found; break;
    case EBUSY: code = kit::Errc::unavailable; break;
    case EAGAIN: code = kit::Errc::timeout; break;
    default: break;
  }
  return errno_error(code, what, err);
}

kit::Error V4l2VideoDevice::errno_error(kit::Errc code, const char* what, int err) noexcept {
  last_errno_ = err;
  return kit::system_call_error(code, path_, what, err);
}

kit::Error V4l2VideoDevice::error(kit::Errc code, const char* reason) const noexcept {
  return kit::Error(code, path_, 0, reason);
}

kit::Status V4l2VideoDevice::open(std::string_view path) {
  close();
  path_.assign(path);
  const int fd = sys_.open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail("open", errno);
  v4l2_capability cap{};
  if (sys_.ioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) {
    const int err = errno;
    sys_.close(fd);
    if (err == ENOTTY || err == EINVAL) return errno_error(kit::Errc::invalid_argument, "VIDIOC_QUERYCAP: not a V4L2 device", err);
    return fail("VIDIOC_QUERYCAP", err);
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    sys_.close(fd);
    return error(kit::Errc::invalid_argument, "not a video capture device with streaming I/O");
  }
  card_.assign(reinterpret_cast<const char*>(cap.card), strnlen(reinterpret_cast<const char*>(cap.card), sizeof cap.card));
  fd_ = fd;
  gone_ = false;
  have_sequence_ = false;
  dropped_ = 0;
  return {};
}

void V4l2VideoDevice::unmap_all() noexcept {
  for (std::uint32_t i = 0; i < count_; ++i) {
    if (buffers_[i].start != nullptr) sys_.munmap(buffers_[i].start, buffers_[i].length);
    buffers_[i] = Buffer{};
  }
  count_ = 0;
}

void V4l2VideoDevice::close() noexcept {
  if (fd_ < 0) return;
  if (streaming_ && !gone_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  unmap_all();
  sys_.close(fd_);
  fd_ = -1;
}

kit::Status V4l2VideoDevice::set_format(std::uint32_t width, std::uint32_t height, VideoFormat& actual) {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "set_format on a closed device");
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = width;
  fmt.fmt.pix.height = height;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (sys_.ioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) {
    if (errno == EINVAL) return errno_error(kit::Errc::invalid_argument, "VIDIOC_S_FMT: 8-bit grey rejected", EINVAL);
    return fail("VIDIOC_S_FMT", errno);
  }
  // A driver adjusts what it cannot do instead of failing: check every field.
  const v4l2_pix_format& pix = fmt.fmt.pix;
  if (pix.pixelformat != V4L2_PIX_FMT_GREY || pix.width != width || pix.height != height ||
      pix.bytesperline < width || pix.sizeimage < pix.bytesperline * height) {
    char reason[128];
    std::snprintf(reason, sizeof reason, "VIDIOC_S_FMT: asked 8-bit grey %ux%u, the device settled on %ux%u", width,
                  height, pix.width, pix.height);
    return error(kit::Errc::invalid_argument, reason);
  }
  format_ = VideoFormat{pix.width, pix.height, pix.bytesperline, pix.sizeimage};
  actual = format_;
  return {};
}

kit::Status V4l2VideoDevice::set_frame_rate(double hz, double& actual_hz) {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "set_frame_rate on a closed device");
  if (!(hz > 0.0) || hz > 1000.0) return error(kit::Errc::invalid_argument, "frame rate outside (0, 1000] Hz");
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (sys_.ioctl(fd_, VIDIOC_G_PARM, &parm) < 0) {
    if (errno == EINVAL) return error(kit::Errc::invalid_argument, "VIDIOC_G_PARM: Invalid argument (no frame rate)");
    return fail("VIDIOC_G_PARM", errno);
  }
  if ((parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) == 0) {
    return error(kit::Errc::invalid_argument, "the device sets no frame rate (no V4L2_CAP_TIMEPERFRAME)");
  }
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(hz * 1000.0));
  if (sys_.ioctl(fd_, VIDIOC_S_PARM, &parm) < 0) {
    if (errno == EINVAL) return error(kit::Errc::invalid_argument, "VIDIOC_S_PARM: Invalid argument (frame rate rejected)");
    return fail("VIDIOC_S_PARM", errno);
  }
  const v4l2_fract tpf = parm.parm.capture.timeperframe;
  if (tpf.numerator == 0 || tpf.denominator == 0) return error(kit::Errc::invalid_argument, "VIDIOC_S_PARM: no frame period back");
  actual_hz = static_cast<double>(tpf.denominator) / static_cast<double>(tpf.numerator);
  return {};
}

kit::Status V4l2VideoDevice::set_control(std::uint32_t id, std::int32_t value) noexcept {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "set a control on a closed device");
  v4l2_control c{};
  c.id = id;
  c.value = value;
  if (sys_.ioctl(fd_, VIDIOC_S_CTRL, &c) < 0) {
    if (errno == EINVAL || errno == ERANGE) {
      return errno_error(kit::Errc::invalid_argument, "VIDIOC_S_CTRL: no such control or value", errno);
    }
    return fail("VIDIOC_S_CTRL", errno);
  }
  return {};
}

kit::Status V4l2VideoDevice::set_exposure(TimeNs exposure) {
  if (kit::Status s = set_control(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL); !s) return s;
  // exposure_absolute is in units of 100 us.
  TimeNs units = (exposure + 50 * kNsPerUs) / (100 * kNsPerUs);
  if (units < 1) units = 1;
  if (units > 0x7FFFFFFF) units = 0x7FFFFFFF;
  return set_control(V4L2_CID_EXPOSURE_ABSOLUTE, static_cast<std::int32_t>(units));
}

kit::Status V4l2VideoDevice::set_gain(std::int32_t gain) { return set_control(V4L2_CID_GAIN, gain); }

kit::Status V4l2VideoDevice::queue(std::uint32_t index) noexcept {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = index;
  if (sys_.ioctl(fd_, VIDIOC_QBUF, &b) < 0) return fail("VIDIOC_QBUF", errno);
  buffers_[index].owner = Owner::device;
  return {};
}

kit::Status V4l2VideoDevice::start_streaming(std::uint32_t buffer_count) {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "start_streaming on a closed device");
  if (streaming_ || count_ != 0) return error(kit::Errc::unavailable, "start_streaming: a ring is already mapped");
  if (buffer_count < 2 || buffer_count > kMaxBuffers) return error(kit::Errc::invalid_argument, "start_streaming: 2 to 16 buffers");
  v4l2_requestbuffers req{};
  req.count = buffer_count;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (sys_.ioctl(fd_, VIDIOC_REQBUFS, &req) < 0) {
    if (errno == EINVAL) return error(kit::Errc::invalid_argument, "VIDIOC_REQBUFS: Invalid argument (no mmap streaming)");
    return fail("VIDIOC_REQBUFS", errno);
  }
  // The driver may give fewer (or more) buffers; fewer than two cannot stream.
  if (req.count < 2 || req.count > kMaxBuffers) {
    v4l2_requestbuffers none{};
    none.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    none.memory = V4L2_MEMORY_MMAP;
    sys_.ioctl(fd_, VIDIOC_REQBUFS, &none);
    return errno_error(kit::Errc::io, "VIDIOC_REQBUFS: fewer than 2 or more than 16 buffers given", ENOMEM);
  }
  auto undo = [&](const kit::Error& e) {
    unmap_all();
    v4l2_requestbuffers none{};
    none.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    none.memory = V4L2_MEMORY_MMAP;
    if (!gone_) sys_.ioctl(fd_, VIDIOC_REQBUFS, &none);
    return kit::Status(e);
  };
  count_ = req.count;
  for (std::uint32_t i = 0; i < count_; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (sys_.ioctl(fd_, VIDIOC_QUERYBUF, &b) < 0) return undo(fail("VIDIOC_QUERYBUF", errno));
    void* p = sys_.mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, static_cast<off_t>(b.m.offset));
    if (p == MAP_FAILED) return undo(fail("mmap", errno));
    buffers_[i] = Buffer{p, b.length, Owner::none};
  }
  for (std::uint32_t i = 0; i < count_; ++i) {
    if (kit::Status s = queue(i); !s) return undo(s.error());
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (sys_.ioctl(fd_, VIDIOC_STREAMON, &type) < 0) return undo(fail("VIDIOC_STREAMON", errno));
  streaming_ = true;
  have_sequence_ = false;
  return {};
}

kit::Status V4l2VideoDevice::restart_streaming() {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "restart_streaming on a closed device");
  if (count_ == 0) return error(kit::Errc::failed_precondition, "restart_streaming without a ring");
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  // STREAMOFF hands every queued buffer back; queue again those the caller does not hold.
  if (sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type) < 0) return fail("VIDIOC_STREAMOFF", errno);
  streaming_ = false;
  for (std::uint32_t i = 0; i < count_; ++i) {
    if (buffers_[i].owner == Owner::device) buffers_[i].owner = Owner::none;
  }
  for (std::uint32_t i = 0; i < count_; ++i) {
    if (buffers_[i].owner == Owner::none) {
      if (kit::Status s = queue(i); !s) return s;
    }
  }
  if (sys_.ioctl(fd_, VIDIOC_STREAMON, &type) < 0) return fail("VIDIOC_STREAMON", errno);
  streaming_ = true;
  have_sequence_ = false;
  return {};
}

kit::Status V4l2VideoDevice::stop_streaming() {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "stop_streaming on a closed device");
  if (streaming_ && !gone_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  // The mappings stay until every frame is back.
  if (buffers_held() != 0) return error(kit::Errc::unavailable, "stop_streaming: the caller still holds frames");
  unmap_all();
  if (!gone_) {
    v4l2_requestbuffers none{};
    none.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    none.memory = V4L2_MEMORY_MMAP;
    if (sys_.ioctl(fd_, VIDIOC_REQBUFS, &none) < 0) return fail("VIDIOC_REQBUFS", errno);
  }
  return {};
}

kit::Result<bool> V4l2VideoDevice::dequeue(VideoFrame& out, TimeNs timeout) {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "dequeue on a closed device");
  if (gone_) return error(kit::Errc::unavailable, "dequeue: the device is gone");
  if (!streaming_) return error(kit::Errc::failed_precondition, "dequeue while not streaming");
  for (int attempt = 0; attempt < 2; ++attempt) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (sys_.ioctl(fd_, VIDIOC_DQBUF, &b) == 0) {
      if (b.index >= count_) return errno_error(kit::Errc::io, "VIDIOC_DQBUF: a buffer index outside the ring", EINVAL);
      buffers_[b.index].owner = Owner::caller;
      out.data = static_cast<const std::uint8_t*>(buffers_[b.index].start);
      out.bytes_used = b.bytesused;
      out.width = format_.width;
      out.height = format_.height;
      out.stride = format_.bytes_per_line;
      out.timestamp = static_cast<TimeNs>(b.timestamp.tv_sec) * kNsPerS +
                      static_cast<TimeNs>(b.timestamp.tv_usec) * kNsPerUs;
      out.sequence = b.sequence;
      out.buffer_index = b.index;
      out.corrupted = (b.flags & V4L2_BUF_FLAG_ERROR) != 0 || b.bytesused < format_.bytes_per_line * format_.height;
      out.dropped_before = 0;
      if (have_sequence_) {
        const std::uint32_t gap = b.sequence - last_sequence_;  // wraps correctly
        if (gap > 1 && gap < 0x80000000u) {
          out.dropped_before = gap - 1;
          dropped_ += gap - 1;
        }
      }
      have_sequence_ = true;
      last_sequence_ = b.sequence;
      return true;
    }
    if (errno != EAGAIN || attempt == 1) {
      if (errno == EAGAIN) return false;
      return fail("VIDIOC_DQBUF", errno);
    }
    pollfd p{fd_, POLLIN, 0};
    const int n = sys_.poll(&p, 1, to_ms(timeout));
    if (n < 0) {
      if (errno == EINTR) return false;
      return fail("poll", errno);
    }
    if (n == 0) return false;
    // POLLERR without POLLIN: the device is gone or stopped; DQBUF says which.
  }
  return false;
}

kit::Status V4l2VideoDevice::release(std::uint32_t index) {
  if (index >= count_ || buffers_[index].owner != Owner::caller) {
    return error(kit::Errc::invalid_argument, "release of a buffer the caller does not hold");
  }
  buffers_[index].owner = Owner::none;
  if (fd_ < 0 || gone_) return {};  // nothing to queue it on; restart or close takes it
  if (!streaming_) return {};       // queued again by restart_streaming()
  return queue(index);
}

std::uint32_t V4l2VideoDevice::buffers_held() const noexcept {
  std::uint32_t n = 0;
  for (std::uint32_t i = 0; i < count_; ++i) n += buffers_[i].owner == Owner::caller ? 1u : 0u;
  return n;
}

}  // namespace hal::posix
