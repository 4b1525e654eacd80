#include "hal/sim/emulators/camera/v4l2_camera_emulator.hpp"

#include <fcntl.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace hal::sim::emulators::camera {

namespace {
constexpr std::uint32_t kOffsetStep = 1u << 20;  // buffer i is mapped at offset i * 1 MiB
constexpr std::uint32_t kMinBuffers = 2;
constexpr std::uint32_t kMaxBuffers = 8;
constexpr std::uint32_t kMaxFps = 87;

template <typename T>
T clamp(T v, T lo, T hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}
}  // namespace

FrameSource uniform_scene(double radiance_per_ms) {
  return [radiance_per_ms](const CaptureSettings& s, std::span<std::uint8_t> image) {
    const double level = radiance_per_ms * (static_cast<double>(s.exposure) / 1e6) * (1.0 + s.gain / 50.0);
    for (std::uint32_t y = 0; y < s.height; ++y) {
      for (std::uint32_t x = 0; x < s.width; ++x) {
        const double texture = static_cast<double>(((x / 8 + y / 8) % 2) * 8) - 4.0;  // a +-4 checkerboard
        const double v = level + texture;
        image[static_cast<std::size_t>(y) * s.stride + x] =
            static_cast<std::uint8_t>(v <= 0.0 ? 0 : (v >= 255.0 ? 255 : v));
      }
    }
  };
}

V4l2CameraEmulator::V4l2CameraEmulator(Clock& clock, std::string path, FrameSource source)
    : clock_(clock), path_(std::move(path)), source_(std::move(source)) {}

V4l2CameraEmulator::~V4l2CameraEmulator() = default;

void V4l2CameraEmulator::set_stalled(bool on) {
  std::lock_guard lock(mu_);
  stalled_ = on;
  if (!on && streaming_) next_capture_ = clock_.now() + period_locked();
}
void V4l2CameraEmulator::lose_frames(int n) {
  std::lock_guard lock(mu_);
  lose_ += n;
}
void V4l2CameraEmulator::deliver_late(int n, TimeNs delay) {
  std::lock_guard lock(mu_);
  late_ += n;
  late_by_ = delay;
}
void V4l2CameraEmulator::corrupt_frames(int n) {
  std::lock_guard lock(mu_);
  corrupt_ += n;
}
void V4l2CameraEmulator::disconnect() {
  std::lock_guard lock(mu_);
  present_ = false;
  streaming_ = false;
  ++generation_;  // every open fd is now stale
  queued_.clear();
  done_.clear();
  // Buffers that are mapped stay alive through mappings_; the rest go.
  buffers_.clear();
  owner_fd_ = -1;
}
void V4l2CameraEmulator::reconnect() {
  std::lock_guard lock(mu_);
  present_ = true;
  width_ = kSensorWidth;
  height_ = kSensorHeight;
  timeperframe_ = {1, 20};
  sequence_ = 0;
}
void V4l2CameraEmulator::set_exposure_controls(bool present) {
  std::lock_guard lock(mu_);
  exposure_controls_ = present;
}
CameraEmulatorCounters V4l2CameraEmulator::counters() const {
  std::lock_guard lock(mu_);
  return counters_;
}
std::vector<unsigned long> V4l2CameraEmulator::ioctl_log() const {
  std::lock_guard lock(mu_);
  return log_;
}
void V4l2CameraEmulator::clear_ioctl_log() {
  std::lock_guard lock(mu_);
  log_.clear();
}
TimeNs V4l2CameraEmulator::exposure() const {
  std::lock_guard lock(mu_);
  return static_cast<TimeNs>(exposure_units_) * 100 * kNsPerUs;
}
std::int32_t V4l2CameraEmulator::gain() const {
  std::lock_guard lock(mu_);
  return gain_;
}
double V4l2CameraEmulator::frame_rate() const {
  std::lock_guard lock(mu_);
  return static_cast<double>(timeperframe_.denominator) / static_cast<double>(timeperframe_.numerator);
}
int V4l2CameraEmulator::open_fds() const {
  std::lock_guard lock(mu_);
  return static_cast<int>(fds_.size());
}
int V4l2CameraEmulator::mapped_buffers() const {
  std::lock_guard lock(mu_);
  return static_cast<int>(mappings_.size());
}

TimeNs V4l2CameraEmulator::period_locked() const {
  return static_cast<TimeNs>(timeperframe_.numerator) * kNsPerS / static_cast<TimeNs>(timeperframe_.denominator);
}

int V4l2CameraEmulator::open(const char* path, int flags) {
  std::lock_guard lock(mu_);
  if (path_ != path || !present_) {
    errno = ENOENT;
    return -1;
  }
  if ((flags & O_ACCMODE) != O_RDWR) {
    errno = EINVAL;
    return -1;
  }
  const int fd = next_fd_++;
  fds_[fd] = Fd{(flags & O_NONBLOCK) != 0, generation_};
  return fd;
}

void V4l2CameraEmulator::free_buffers_locked() {
  buffers_.clear();
  queued_.clear();
  done_.clear();
  owner_fd_ = -1;
}

int V4l2CameraEmulator::close(int fd) {
  std::lock_guard lock(mu_);
  auto it = fds_.find(fd);
  if (it == fds_.end()) {
    errno = EBADF;
    return -1;
  }
  if (fd == owner_fd_) {
    streaming_ = false;
    free_buffers_locked();  // mapped ones live on in mappings_ until munmap
  }
  fds_.erase(it);
  return 0;
}

void V4l2CameraEmulator::capture_until_locked(TimeNs now) {
  if (!streaming_ || stalled_) return;
  const TimeNs period = period_locked();
  while (next_capture_ <= now) {
    const TimeNs t = next_capture_;
    next_capture_ += period;
    const std::uint32_t seq = sequence_++;
    ++counters_.captures;
    if (lose_ > 0) {
      --lose_;
      ++counters_.lost;
      continue;
    }
    if (queued_.empty()) {
      ++counters_.no_buffer;
      continue;
    }
    const std::uint32_t index = queued_.front();
    queued_.pop_front();
    Buffer& b = buffers_[index];
    const std::uint32_t stride = width_;
    CaptureSettings s{t, seq, static_cast<TimeNs>(exposure_units_) * 100 * kNsPerUs, gain_, width_, height_, stride};
    source_(s, std::span<std::uint8_t>(b.memory->data(), static_cast<std::size_t>(stride) * height_));
    b.queued = false;
    b.done = true;
    b.info.bytesused = stride * height_;
    b.info.sequence = seq;
    b.info.timestamp.tv_sec = static_cast<decltype(b.info.timestamp.tv_sec)>(t / kNsPerS);
    b.info.timestamp.tv_usec = static_cast<decltype(b.info.timestamp.tv_usec)>((t % kNsPerS) / kNsPerUs);
    b.info.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_DONE;
    if (corrupt_ > 0) {
      --corrupt_;
      b.info.flags |= V4L2_BUF_FLAG_ERROR;
    }
    b.available_at = t;
    if (late_ > 0) {
      --late_;
      b.available_at = t + late_by_;
    }
    done_.push_back(index);
    ++counters_.delivered;
  }
}

bool V4l2CameraEmulator::frame_ready_locked(TimeNs now) const {
  return !done_.empty() && buffers_[done_.front()].available_at <= now;
}

TimeNs V4l2CameraEmulator::next_event_locked() const {
  if (!done_.empty()) return buffers_[done_.front()].available_at;
  if (!streaming_ || stalled_) return INT64_MAX;
  return next_capture_;
}

int V4l2CameraEmulator::ioctl(int fd, unsigned long request, void* arg) {
  std::lock_guard lock(mu_);
  ++counters_.ioctls;
  if (log_.size() < kMaxLog) log_.push_back(request);  // bounded: a long simulation must not grow it
  return ioctl_locked(fd, request, arg);
}

int V4l2CameraEmulator::ioctl_locked(int fd, unsigned long request, void* arg) {
  auto it = fds_.find(fd);
  if (it == fds_.end()) {
    errno = EBADF;
    return -1;
  }
  if (it->second.generation != generation_) {
    errno = ENODEV;
    return -1;
  }
  const bool has_buffers = !buffers_.empty();
  const bool other_owner = owner_fd_ >= 0 && owner_fd_ != fd;
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      *cap = v4l2_capability{};
      std::strncpy(reinterpret_cast<char*>(cap->driver), "mav-ueye-emu", sizeof cap->driver - 1);
      std::strncpy(reinterpret_cast<char*>(cap->card), "UI-1221LE-M emulated", sizeof cap->card - 1);
      std::strncpy(reinterpret_cast<char*>(cap->bus_info), "usb-0000:00:1d.0-1", sizeof cap->bus_info - 1);
      cap->version = 0x050A00;
      cap->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      cap->capabilities = cap->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_G_FMT:
    case VIDIOC_S_FMT:
    case VIDIOC_TRY_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) {
        errno = EINVAL;
        return -1;
      }
      std::uint32_t w = width_, h = height_;
      if (request != VIDIOC_G_FMT) {
        if (request == VIDIOC_S_FMT && (has_buffers || streaming_)) {
          errno = EBUSY;
          return -1;
        }
        w = clamp<std::uint32_t>(f->fmt.pix.width, 32, kSensorWidth) & ~3u;
        h = clamp<std::uint32_t>(f->fmt.pix.height, 32, kSensorHeight);
        if (request == VIDIOC_S_FMT) {
          width_ = w;
          height_ = h;
        }
      }
      f->fmt.pix = v4l2_pix_format{};
      f->fmt.pix.width = w;
      f->fmt.pix.height = h;
      f->fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;  // the only one: anything else is adjusted to it
      f->fmt.pix.field = V4L2_FIELD_NONE;
      f->fmt.pix.bytesperline = w;
      f->fmt.pix.sizeimage = w * h;
      f->fmt.pix.colorspace = V4L2_COLORSPACE_RAW;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* p = static_cast<v4l2_streamparm*>(arg);
      if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) {
        errno = EINVAL;
        return -1;
      }
      if (request == VIDIOC_S_PARM) {
        const v4l2_fract want = p->parm.capture.timeperframe;
        if (want.numerator != 0 && want.denominator != 0) {
          // Whole frames per second, 1..87 (what the emulated sensor offers).
          const std::uint64_t fps =
              (static_cast<std::uint64_t>(want.denominator) + want.numerator / 2) / want.numerator;
          timeperframe_ = {1, static_cast<std::uint32_t>(clamp<std::uint64_t>(fps, 1, kMaxFps))};
        }
      }
      p->parm.capture = v4l2_captureparm{};
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe = timeperframe_;
      p->parm.capture.readbuffers = kMinBuffers;
      return 0;
    }
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL: {
      auto* c = static_cast<v4l2_control*>(arg);
      std::int32_t* target = nullptr;
      std::int32_t lo = 0, hi = 0;
      const bool exposure_id = c->id == V4L2_CID_EXPOSURE_AUTO || c->id == V4L2_CID_EXPOSURE_ABSOLUTE;
      if (exposure_id && !exposure_controls_) {
        errno = EINVAL;  // what a driver without the control says
        return -1;
      }
      switch (c->id) {
        case V4L2_CID_EXPOSURE_AUTO:
          target = &exposure_auto_;
          lo = V4L2_EXPOSURE_AUTO;
          hi = V4L2_EXPOSURE_APERTURE_PRIORITY;
          break;
        case V4L2_CID_EXPOSURE_ABSOLUTE:
          target = &exposure_units_;
          lo = 1;
          hi = 10000;
          break;
        case V4L2_CID_GAIN:
          target = &gain_;
          lo = 0;
          hi = 100;
          break;
        default:
          errno = EINVAL;
          return -1;
      }
      if (request == VIDIOC_G_CTRL) {
        c->value = *target;
        return 0;
      }
      if (c->value < lo || c->value > hi) {
        errno = ERANGE;
        return -1;
      }
      *target = c->value;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP) {
        errno = EINVAL;
        return -1;
      }
      if (other_owner || streaming_) {
        errno = EBUSY;
        return -1;
      }
      for (const Buffer& b : buffers_) {
        if (b.maps > 0) {
          errno = EBUSY;  // vb2: buffers still mapped
          return -1;
        }
      }
      free_buffers_locked();
      if (r->count == 0) return 0;
      r->count = clamp(r->count, kMinBuffers, kMaxBuffers);
      buffers_.resize(r->count);
      for (std::uint32_t i = 0; i < r->count; ++i) {
        Buffer& b = buffers_[i];
        b.memory = std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(width_) * height_);
        b.info = v4l2_buffer{};
        b.info.index = i;
        b.info.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.info.memory = V4L2_MEMORY_MMAP;
        b.info.length = width_ * height_;
        b.info.m.offset = i * kOffsetStep;
      }
      owner_fd_ = fd;
      return 0;
    }
    case VIDIOC_QUERYBUF:
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->index >= buffers_.size() || other_owner) {
        errno = EINVAL;
        return -1;
      }
      Buffer& buf = buffers_[b->index];
      if (request == VIDIOC_QUERYBUF) {
        *b = buf.info;
        b->flags = (buf.queued ? V4L2_BUF_FLAG_QUEUED : 0u) | (buf.done ? V4L2_BUF_FLAG_DONE : 0u) |
                   (buf.maps > 0 ? V4L2_BUF_FLAG_MAPPED : 0u) | V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
        return 0;
      }
      if (b->memory != V4L2_MEMORY_MMAP || buf.queued || buf.done) {
        errno = EINVAL;
        return -1;
      }
      buf.queued = true;
      queued_.push_back(b->index);
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->memory != V4L2_MEMORY_MMAP || other_owner || !streaming_) {
        errno = EINVAL;
        return -1;
      }
      const TimeNs now = clock_.now();
      capture_until_locked(now);
      if (!frame_ready_locked(now)) {
        errno = EAGAIN;  // the backend opens non-blocking; a blocking read is not emulated
        return -1;
      }
      const std::uint32_t index = done_.front();
      done_.pop_front();
      Buffer& buf = buffers_[index];
      buf.done = false;
      *b = buf.info;
      return 0;
    }
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF: {
      const int* type = static_cast<const int*>(arg);
      if (*type != V4L2_BUF_TYPE_VIDEO_CAPTURE || other_owner) {
        errno = EINVAL;
        return -1;
      }
      if (request == VIDIOC_STREAMON) {
        if (buffers_.empty()) {
          errno = EINVAL;
          return -1;
        }
        if (!streaming_) {
          streaming_ = true;
          sequence_ = 0;
          next_capture_ = clock_.now() + period_locked();
        }
        return 0;
      }
      streaming_ = false;
      for (Buffer& b : buffers_) b.queued = b.done = false;
      queued_.clear();
      done_.clear();
      return 0;
    }
    default:
      errno = ENOTTY;
      return -1;
  }
}

void* V4l2CameraEmulator::mmap(void*, std::size_t length, int prot, int flags, int fd, off_t offset) {
  std::lock_guard lock(mu_);
  auto it = fds_.find(fd);
  if (it == fds_.end()) {
    errno = EBADF;
    return MAP_FAILED;
  }
  if (it->second.generation != generation_) {
    errno = ENODEV;
    return MAP_FAILED;
  }
  if ((flags & MAP_SHARED) == 0 || (prot & PROT_READ) == 0) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  for (Buffer& b : buffers_) {
    if (static_cast<off_t>(b.info.m.offset) == offset) {
      if (length == 0 || length > b.info.length) {
        errno = EINVAL;
        return MAP_FAILED;
      }
      if (b.maps > 0) {  // one mapping per buffer in this emulator
        errno = EINVAL;
        return MAP_FAILED;
      }
      ++b.maps;
      mappings_[b.memory->data()] = b.memory;
      return b.memory->data();
    }
  }
  errno = EINVAL;
  return MAP_FAILED;
}

int V4l2CameraEmulator::munmap(void* addr, std::size_t) {
  std::lock_guard lock(mu_);
  auto it = mappings_.find(addr);
  if (it == mappings_.end()) {
    errno = EINVAL;
    return -1;
  }
  for (Buffer& b : buffers_) {
    if (b.memory == it->second && b.maps > 0) --b.maps;
  }
  mappings_.erase(it);
  return 0;
}

int V4l2CameraEmulator::poll(pollfd* fds, nfds_t n, int timeout_ms) {
  const TimeNs start = clock_.now();
  const TimeNs deadline = timeout_ms < 0 ? INT64_MAX : start + static_cast<TimeNs>(timeout_ms) * kNsPerMs;
  for (;;) {
    TimeNs wake = deadline;
    {
      std::lock_guard lock(mu_);
      const TimeNs now = clock_.now();
      capture_until_locked(now);
      int ready = 0;
      for (nfds_t i = 0; i < n; ++i) {
        fds[i].revents = 0;
        auto it = fds_.find(fds[i].fd);
        if (it == fds_.end()) {
          fds[i].revents = POLLNVAL;
        } else if (it->second.generation != generation_) {
          fds[i].revents = POLLERR | POLLHUP;
        } else if (!streaming_) {
          fds[i].revents = POLLERR;  // vb2: poll on a stream that is off
        } else if (frame_ready_locked(now)) {
          fds[i].revents = static_cast<short>(fds[i].events & POLLIN);
        }
        if (fds[i].revents != 0) ++ready;
      }
      if (ready > 0 || now >= deadline) return ready;
      const TimeNs next = next_event_locked();
      if (next < wake) wake = next;
    }
    // Outside the lock: a real clock sleeps, a virtual clock moves forward.
    // Real time is slept in slices, so a disconnect from another thread is seen.
    if (!clock_.is_virtual() && wake - clock_.now() > 5 * kNsPerMs) wake = clock_.now() + 5 * kNsPerMs;
    if (wake == INT64_MAX) return 0;
    clock_.sleep_until(wake);
  }
}

}  // namespace hal::sim::emulators::camera
