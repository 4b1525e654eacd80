#include "hal/posix/video/v4l2_video_device.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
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

VideoError V4l2VideoDevice::fail(int err) noexcept {
  last_errno_ = err;
  switch (err) {
    case ENODEV:
    case ENXIO:
      gone_ = true;
      return fd_ >= 0 ? VideoError::device_gone : VideoError::no_device;
    case ENOENT: return VideoError::no_device;
    case EACCES:
    case EPERM: return VideoError::permission;
    case EBUSY: return VideoError::busy;
    case EAGAIN: return VideoError::timeout;
    default: return VideoError::io;
  }
}

VideoError V4l2VideoDevice::open(std::string_view path) {
  close();
  const std::string p(path);
  const int fd = sys_.open(p.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return fail(errno);
  v4l2_capability cap{};
  if (sys_.ioctl(fd, VIDIOC_QUERYCAP, &cap) < 0) {
    const int err = errno;
    sys_.close(fd);
    return err == ENOTTY || err == EINVAL ? (last_errno_ = err, VideoError::not_capture_device) : fail(err);
  }
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    sys_.close(fd);
    return VideoError::not_capture_device;
  }
  card_.assign(reinterpret_cast<const char*>(cap.card), strnlen(reinterpret_cast<const char*>(cap.card), sizeof cap.card));
  fd_ = fd;
  gone_ = false;
  have_sequence_ = false;
  dropped_ = 0;
  return VideoError::ok;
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

VideoError V4l2VideoDevice::set_format(std::uint32_t width, std::uint32_t height, VideoFormat& actual) {
  if (fd_ < 0) return VideoError::not_open;
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = width;
  fmt.fmt.pix.height = height;
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (sys_.ioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) {
    return errno == EINVAL ? (last_errno_ = EINVAL, VideoError::format_rejected) : fail(errno);
  }
  // A driver adjusts what it cannot do instead of failing: check every field.
  const v4l2_pix_format& pix = fmt.fmt.pix;
  if (pix.pixelformat != V4L2_PIX_FMT_GREY || pix.width != width || pix.height != height ||
      pix.bytesperline < width || pix.sizeimage < pix.bytesperline * height) {
    return VideoError::format_rejected;
  }
  format_ = VideoFormat{pix.width, pix.height, pix.bytesperline, pix.sizeimage};
  actual = format_;
  return VideoError::ok;
}

VideoError V4l2VideoDevice::set_frame_rate(double hz, double& actual_hz) {
  if (fd_ < 0) return VideoError::not_open;
  if (!(hz > 0.0) || hz > 1000.0) return VideoError::rate_rejected;
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (sys_.ioctl(fd_, VIDIOC_G_PARM, &parm) < 0) return errno == EINVAL ? VideoError::rate_rejected : fail(errno);
  if ((parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) == 0) return VideoError::rate_rejected;
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(hz * 1000.0));
  if (sys_.ioctl(fd_, VIDIOC_S_PARM, &parm) < 0) return errno == EINVAL ? VideoError::rate_rejected : fail(errno);
  const v4l2_fract tpf = parm.parm.capture.timeperframe;
  if (tpf.numerator == 0 || tpf.denominator == 0) return VideoError::rate_rejected;
  actual_hz = static_cast<double>(tpf.denominator) / static_cast<double>(tpf.numerator);
  return VideoError::ok;
}

VideoError V4l2VideoDevice::set_control(std::uint32_t id, std::int32_t value) noexcept {
  if (fd_ < 0) return VideoError::not_open;
  v4l2_control c{};
  c.id = id;
  c.value = value;
  if (sys_.ioctl(fd_, VIDIOC_S_CTRL, &c) < 0) {
    if (errno == EINVAL || errno == ERANGE) {
      last_errno_ = errno;
      return VideoError::control_rejected;
    }
    return fail(errno);
  }
  return VideoError::ok;
}

VideoError V4l2VideoDevice::set_exposure(TimeNs exposure) {
  if (const VideoError e = set_control(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL); e != VideoError::ok) return e;
  // exposure_absolute is in units of 100 us.
  TimeNs units = (exposure + 50 * kNsPerUs) / (100 * kNsPerUs);
  if (units < 1) units = 1;
  if (units > 0x7FFFFFFF) units = 0x7FFFFFFF;
  return set_control(V4L2_CID_EXPOSURE_ABSOLUTE, static_cast<std::int32_t>(units));
}

VideoError V4l2VideoDevice::set_gain(std::int32_t gain) { return set_control(V4L2_CID_GAIN, gain); }

VideoError V4l2VideoDevice::queue(std::uint32_t index) noexcept {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = index;
  if (sys_.ioctl(fd_, VIDIOC_QBUF, &b) < 0) return fail(errno);
  buffers_[index].owner = Owner::device;
  return VideoError::ok;
}

VideoError V4l2VideoDevice::start_streaming(std::uint32_t buffer_count) {
  if (fd_ < 0) return VideoError::not_open;
  if (streaming_ || count_ != 0) return VideoError::busy;
  if (buffer_count < 2 || buffer_count > kMaxBuffers) return VideoError::invalid_buffer;
  v4l2_requestbuffers req{};
  req.count = buffer_count;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (sys_.ioctl(fd_, VIDIOC_REQBUFS, &req) < 0) return errno == EINVAL ? VideoError::not_capture_device : fail(errno);
  // The driver may give fewer (or more) buffers; fewer than two cannot stream.
  if (req.count < 2 || req.count > kMaxBuffers) {
    v4l2_requestbuffers none{};
    none.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    none.memory = V4L2_MEMORY_MMAP;
    sys_.ioctl(fd_, VIDIOC_REQBUFS, &none);
    last_errno_ = ENOMEM;
    return VideoError::io;
  }
  auto undo = [&](VideoError e) {
    unmap_all();
    v4l2_requestbuffers none{};
    none.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    none.memory = V4L2_MEMORY_MMAP;
    if (!gone_) sys_.ioctl(fd_, VIDIOC_REQBUFS, &none);
    return e;
  };
  count_ = req.count;
  for (std::uint32_t i = 0; i < count_; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (sys_.ioctl(fd_, VIDIOC_QUERYBUF, &b) < 0) return undo(fail(errno));
    void* p = sys_.mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, static_cast<off_t>(b.m.offset));
    if (p == MAP_FAILED) return undo(fail(errno));
    buffers_[i] = Buffer{p, b.length, Owner::none};
  }
  for (std::uint32_t i = 0; i < count_; ++i) {
    if (const VideoError e = queue(i); e != VideoError::ok) return undo(e);
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (sys_.ioctl(fd_, VIDIOC_STREAMON, &type) < 0) return undo(fail(errno));
  streaming_ = true;
  have_sequence_ = false;
  return VideoError::ok;
}

VideoError V4l2VideoDevice::restart_streaming() {
  if (fd_ < 0) return VideoError::not_open;
  if (count_ == 0) return VideoError::not_streaming;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  // STREAMOFF hands every queued buffer back; queue again those the caller does not hold.
  if (sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type) < 0) return fail(errno);
  streaming_ = false;
  for (std::uint32_t i = 0; i < count_; ++i) {
    if (buffers_[i].owner == Owner::device) buffers_[i].owner = Owner::none;
  }
  for (std::uint32_t i = 0; i < count_; ++i) {
    if (buffers_[i].owner == Owner::none) {
      if (const VideoError e = queue(i); e != VideoError::ok) return e;
    }
  }
  if (sys_.ioctl(fd_, VIDIOC_STREAMON, &type) < 0) return fail(errno);
  streaming_ = true;
  have_sequence_ = false;
  return VideoError::ok;
}

VideoError V4l2VideoDevice::stop_streaming() {
  if (fd_ < 0) return VideoError::not_open;
  if (streaming_ && !gone_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  if (buffers_held() != 0) return VideoError::busy;  // mappings stay until every frame is back
  unmap_all();
  if (!gone_) {
    v4l2_requestbuffers none{};
    none.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    none.memory = V4L2_MEMORY_MMAP;
    if (sys_.ioctl(fd_, VIDIOC_REQBUFS, &none) < 0) return fail(errno);
  }
  return VideoError::ok;
}

VideoError V4l2VideoDevice::dequeue(VideoFrame& out, TimeNs timeout) {
  if (fd_ < 0) return VideoError::not_open;
  if (gone_) return VideoError::device_gone;
  if (!streaming_) return VideoError::not_streaming;
  for (int attempt = 0; attempt < 2; ++attempt) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (sys_.ioctl(fd_, VIDIOC_DQBUF, &b) == 0) {
      if (b.index >= count_) {
        last_errno_ = EINVAL;
        return VideoError::io;
      }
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
      return VideoError::ok;
    }
    if (errno != EAGAIN || attempt == 1) {
      if (errno == EAGAIN) return VideoError::timeout;
      return fail(errno);
    }
    pollfd p{fd_, POLLIN, 0};
    const int n = sys_.poll(&p, 1, to_ms(timeout));
    if (n < 0) return errno == EINTR ? VideoError::timeout : fail(errno);
    if (n == 0) return VideoError::timeout;
    // POLLERR without POLLIN: the device is gone or stopped; DQBUF says which.
  }
  return VideoError::timeout;
}

VideoError V4l2VideoDevice::release(std::uint32_t index) {
  if (index >= count_ || buffers_[index].owner != Owner::caller) return VideoError::invalid_buffer;
  buffers_[index].owner = Owner::none;
  if (fd_ < 0 || gone_) return VideoError::ok;  // nothing to queue it on; restart or close takes it
  if (!streaming_) return VideoError::ok;       // queued again by restart_streaming()
  return queue(index);
}

std::uint32_t V4l2VideoDevice::buffers_held() const noexcept {
  std::uint32_t n = 0;
  for (std::uint32_t i = 0; i < count_; ++i) n += buffers_[i].owner == Owner::caller ? 1u : 0u;
  return n;
}

}  // namespace hal::posix
