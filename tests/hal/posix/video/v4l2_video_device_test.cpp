// The V4L2 backend against the emulated V4L2 device (the kernel API as
// videobuf2 drivers implement it): each ioctl step, EAGAIN and poll, sequence
// gaps, flags, and a device that disappears and comes back.
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <functional>

#include "hal/posix/video/v4l2_video_device.hpp"
#include "hal/sim/emulators/camera/v4l2_camera_emulator.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/support/outcome.hpp"

using test_support::outcome;
using hal::kNsPerMs;
using hal::kNsPerS;
namespace cam = hal::sim::emulators::camera;

namespace {

// A frame source that writes the sequence number into every pixel.
void sequence_pattern(const cam::CaptureSettings& s, std::span<std::uint8_t> image) {
  std::fill(image.begin(), image.end(), static_cast<std::uint8_t>(s.sequence + 1));
}

// Forwards to the emulator, with one ioctl or mmap made to fail or altered:
// for driver behaviour the emulator does not have.
class Tamper final : public hal::posix::VideoSyscalls {
 public:
  explicit Tamper(hal::posix::VideoSyscalls& inner) : inner_(inner) {}
  std::function<void(unsigned long, void*)> after_ioctl;
  unsigned long fail_request = 0;
  int fail_errno = 0;
  bool fail_mmap = false;
  int open(const char* p, int f) override { return inner_.open(p, f); }
  int close(int fd) override { return inner_.close(fd); }
  int ioctl(int fd, unsigned long r, void* a) override {
    if (r == fail_request) {
      errno = fail_errno;
      return -1;
    }
    const int rc = inner_.ioctl(fd, r, a);
    if (rc == 0 && after_ioctl) after_ioctl(r, a);
    return rc;
  }
  void* mmap(void* a, std::size_t l, int p, int f, int fd, off_t o) override {
    if (fail_mmap) {
      errno = ENOMEM;
      return MAP_FAILED;
    }
    return inner_.mmap(a, l, p, f, fd, o);
  }
  int munmap(void* a, std::size_t l) override { return inner_.munmap(a, l); }
  int poll(pollfd* f, nfds_t n, int t) override { return inner_.poll(f, n, t); }

 private:
  hal::posix::VideoSyscalls& inner_;
};

struct Rig {
  hal::VirtualClock clock{100 * kNsPerS};
  cam::V4l2CameraEmulator emu{clock, "/dev/video0", sequence_pattern};
  hal::posix::V4l2VideoDevice dev{emu};

  void start(std::uint32_t buffers = 4) {
    REQUIRE(outcome(dev.open("/dev/video0")) == "ok");
    hal::VideoFormat f;
    REQUIRE(outcome(dev.set_format(752, 480, f)) == "ok");
    double hz = 0;
    REQUIRE(outcome(dev.set_frame_rate(20.0, hz)) == "ok");
    REQUIRE(outcome(dev.start_streaming(buffers)) == "ok");
  }
};

}  // namespace

TEST_CASE("open fails with no_device for a missing path and reads the card name of a real one") {
  Rig r;
  CHECK(outcome(r.dev.open("/dev/video3")) == "not found");
  CHECK(r.emu.open_fds() == 0);
  REQUIRE(outcome(r.dev.open("/dev/video0")) == "ok");
  CHECK(r.dev.card() == "UI-1221LE-M emulated");
  r.dev.close();
  CHECK(r.emu.open_fds() == 0);
}

TEST_CASE("a device without capture or streaming capability is refused and closed") {
  hal::VirtualClock clock;
  cam::V4l2CameraEmulator emu{clock, "/dev/video0", sequence_pattern};
  Tamper t(emu);
  t.after_ioctl = [](unsigned long r, void* a) {
    if (r == VIDIOC_QUERYCAP) static_cast<v4l2_capability*>(a)->device_caps &= ~V4L2_CAP_STREAMING;
  };
  hal::posix::V4l2VideoDevice dev(t);
  CHECK(outcome(dev.open("/dev/video0")) == "invalid argument");
  CHECK(emu.open_fds() == 0);
}

TEST_CASE("start-up makes the V4L2 calls in order: caps, format, rate, controls, buffers, stream on") {
  Rig r;
  REQUIRE(outcome(r.dev.open("/dev/video0")) == "ok");
  hal::VideoFormat f;
  REQUIRE(outcome(r.dev.set_format(752, 480, f)) == "ok");
  CHECK(f.width == 752);
  CHECK(f.height == 480);
  CHECK(f.bytes_per_line == 752);
  CHECK(f.image_size == 752u * 480u);
  double hz = 0;
  REQUIRE(outcome(r.dev.set_frame_rate(20.0, hz)) == "ok");
  CHECK(hz == 20.0);
  CHECK(r.emu.frame_rate() == 20.0);
  REQUIRE(outcome(r.dev.set_exposure(5 * kNsPerMs)) == "ok");
  CHECK(r.emu.exposure() == 5 * kNsPerMs);
  REQUIRE(outcome(r.dev.set_gain(30)) == "ok");
  CHECK(r.emu.gain() == 30);
  REQUIRE(outcome(r.dev.start_streaming(4)) == "ok");
  CHECK(r.dev.streaming());
  CHECK(r.dev.buffer_count() == 4);
  CHECK(r.emu.mapped_buffers() == 4);
  const std::vector<unsigned long> expect{
      VIDIOC_QUERYCAP, VIDIOC_S_FMT,   VIDIOC_G_PARM,   VIDIOC_S_PARM,   VIDIOC_S_CTRL,   VIDIOC_S_CTRL,
      VIDIOC_S_CTRL,   VIDIOC_REQBUFS, VIDIOC_QUERYBUF, VIDIOC_QUERYBUF, VIDIOC_QUERYBUF, VIDIOC_QUERYBUF,
      VIDIOC_QBUF,     VIDIOC_QBUF,    VIDIOC_QBUF,     VIDIOC_QBUF,     VIDIOC_STREAMON};
  CHECK(r.emu.ioctl_log() == expect);
}

TEST_CASE("a size or pixel format the driver adjusts is reported as format_rejected") {
  Rig r;
  REQUIRE(outcome(r.dev.open("/dev/video0")) == "ok");
  hal::VideoFormat f;
  CHECK(outcome(r.dev.set_format(800, 600, f)) == "invalid argument");  // clamped to the sensor
  CHECK(outcome(r.dev.set_format(750, 480, f)) == "invalid argument");  // rounded to 748
  Tamper t(r.emu);
  t.after_ioctl = [](unsigned long req, void* a) {
    if (req == VIDIOC_S_FMT) static_cast<v4l2_format*>(a)->fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
  };
  hal::posix::V4l2VideoDevice other(t);
  REQUIRE(outcome(other.open("/dev/video0")) == "ok");
  CHECK(outcome(other.set_format(752, 480, f)) == "invalid argument");
}

TEST_CASE("controls out of the device's range are rejected - calls on a closed device say not_open") {
  Rig r;
  hal::VideoFormat f;
  double hz;
  CHECK(outcome(r.dev.set_format(752, 480, f)) == "failed precondition");
  CHECK(outcome(r.dev.set_frame_rate(20, hz)) == "failed precondition");
  CHECK(outcome(r.dev.set_gain(1)) == "failed precondition");
  hal::VideoFrame fr;
  CHECK(outcome(r.dev.dequeue(fr, 0)) == "failed precondition");
  REQUIRE(outcome(r.dev.open("/dev/video0")) == "ok");
  CHECK(outcome(r.dev.set_gain(101)) == "invalid argument");
  CHECK(r.dev.last_errno() == ERANGE);
  CHECK(outcome(r.dev.set_exposure(2 * kNsPerS)) == "invalid argument");
  CHECK(outcome(r.dev.set_frame_rate(-1, hz)) == "invalid argument");
  CHECK(outcome(r.dev.dequeue(fr, 0)) == "failed precondition");
}

TEST_CASE("a dequeue with nothing done gets EAGAIN, polls, and returns the frame with the driver's stamp") {
  Rig r;
  r.start();
  const hal::TimeNs t0 = r.clock.now();
  hal::VideoFrame f;
  CHECK(outcome(r.dev.dequeue(f, 0)) == "nothing");
  REQUIRE(outcome(r.dev.dequeue(f, 200 * kNsPerMs)) == "ok");
  CHECK(f.timestamp == t0 + 50 * kNsPerMs);  // first capture one period after STREAMON
  CHECK(f.sequence == 0);
  CHECK(f.width == 752);
  CHECK(f.height == 480);
  CHECK(f.stride == 752);
  CHECK(f.bytes_used == 752u * 480u);
  CHECK_FALSE(f.corrupted);
  CHECK(f.data[0] == 1);
  CHECK(f.data[752 * 480 - 1] == 1);
  CHECK(r.dev.buffers_held() == 1);
  REQUIRE(outcome(r.dev.release(f.buffer_index)) == "ok");
  CHECK(outcome(r.dev.release(f.buffer_index)) == "invalid argument");
  CHECK(outcome(r.dev.release(99)) == "invalid argument");
  REQUIRE(outcome(r.dev.dequeue(f, 200 * kNsPerMs)) == "ok");
  CHECK(f.sequence == 1);
  CHECK(f.data[0] == 2);
  CHECK(r.dev.dropped_frames() == 0);
}

TEST_CASE("frames lost for want of a free buffer show as a sequence gap and are counted") {
  Rig r;
  r.start(2);
  hal::VideoFrame a, b, c;
  REQUIRE(outcome(r.dev.dequeue(a, 200 * kNsPerMs)) == "ok");
  REQUIRE(outcome(r.dev.dequeue(b, 200 * kNsPerMs)) == "ok");
  // Both buffers held: the next three captures have nowhere to go.
  r.clock.advance_by(150 * kNsPerMs);
  CHECK(outcome(r.dev.dequeue(c, 0)) == "nothing");
  REQUIRE(r.dev.release(a.buffer_index).ok());
  REQUIRE(outcome(r.dev.dequeue(c, 200 * kNsPerMs)) == "ok");
  CHECK(c.sequence == b.sequence + 4);
  CHECK(c.dropped_before == 3);
  CHECK(r.dev.dropped_frames() == 3);
  CHECK(r.emu.counters().no_buffer == 3);
}

TEST_CASE("lost, corrupted and late frames: gap counted, error flag passed on, capture stamp kept") {
  Rig r;
  r.start();
  hal::VideoFrame f;
  REQUIRE(outcome(r.dev.dequeue(f, 200 * kNsPerMs)) == "ok");
  REQUIRE(r.dev.release(f.buffer_index).ok());
  SECTION("lost") {
    r.emu.lose_frames(2);
    REQUIRE(outcome(r.dev.dequeue(f, 500 * kNsPerMs)) == "ok");
    CHECK(f.dropped_before == 2);
    CHECK(r.dev.dropped_frames() == 2);
  }
  SECTION("corrupted") {
    r.emu.corrupt_frames(1);
    REQUIRE(outcome(r.dev.dequeue(f, 500 * kNsPerMs)) == "ok");
    CHECK(f.corrupted);
    REQUIRE(r.dev.release(f.buffer_index).ok());
    REQUIRE(outcome(r.dev.dequeue(f, 500 * kNsPerMs)) == "ok");
    CHECK_FALSE(f.corrupted);
  }
  SECTION("late") {
    r.emu.deliver_late(1, 30 * kNsPerMs);
    const hal::TimeNs capture = r.clock.now() + 50 * kNsPerMs;
    REQUIRE(outcome(r.dev.dequeue(f, 500 * kNsPerMs)) == "ok");
    CHECK(r.clock.now() == capture + 30 * kNsPerMs);
    CHECK(f.timestamp == capture);
  }
}

TEST_CASE("restarting the stream keeps held buffers held and mapped, and frames flow again") {
  Rig r;
  r.start(4);
  hal::VideoFrame held;
  REQUIRE(outcome(r.dev.dequeue(held, 200 * kNsPerMs)) == "ok");
  REQUIRE(outcome(r.dev.restart_streaming()) == "ok");
  CHECK(r.dev.buffers_held() == 1);
  CHECK(r.emu.mapped_buffers() == 4);
  CHECK(held.data[0] == 1);  // still the same, still readable
  hal::VideoFrame f;
  REQUIRE(outcome(r.dev.dequeue(f, 200 * kNsPerMs)) == "ok");
  CHECK(f.sequence == 0);           // the driver restarted its count
  CHECK(r.dev.dropped_frames() == 0);  // which is not a gap
  CHECK(f.buffer_index != held.buffer_index);
  REQUIRE(outcome(r.dev.release(held.buffer_index)) == "ok");
  REQUIRE(outcome(r.dev.release(f.buffer_index)) == "ok");
}

TEST_CASE("stopping while frames are held is busy - once released the ring is unmapped and freed") {
  Rig r;
  r.start(3);
  hal::VideoFrame f;
  REQUIRE(outcome(r.dev.dequeue(f, 200 * kNsPerMs)) == "ok");
  r.emu.clear_ioctl_log();
  CHECK(outcome(r.dev.stop_streaming()) == "unavailable");
  CHECK_FALSE(r.dev.streaming());
  CHECK(r.emu.ioctl_log() == std::vector<unsigned long>{VIDIOC_STREAMOFF});  // stopped, not freed
  CHECK(r.emu.mapped_buffers() == 3);
  CHECK(f.data[0] == 1);
  REQUIRE(outcome(r.dev.release(f.buffer_index)) == "ok");
  r.emu.clear_ioctl_log();
  REQUIRE(outcome(r.dev.stop_streaming()) == "ok");
  CHECK(r.emu.mapped_buffers() == 0);
  CHECK(r.emu.ioctl_log() == std::vector<unsigned long>{VIDIOC_REQBUFS});  // count 0: freed
  // The format may change again now that no buffers exist.
  hal::VideoFormat fmt;
  CHECK(outcome(r.dev.set_format(640, 480, fmt)) == "ok");
}

TEST_CASE("the format cannot change while streaming (EBUSY)") {
  Rig r;
  r.start();
  hal::VideoFormat f;
  CHECK(outcome(r.dev.set_format(640, 480, f)) == "unavailable");
}

TEST_CASE("a driver that grants fewer than two buffers, or a failing mmap, leaves nothing mapped") {
  hal::VirtualClock clock;
  cam::V4l2CameraEmulator emu{clock, "/dev/video0", sequence_pattern};
  Tamper t(emu);
  hal::posix::V4l2VideoDevice dev(t);
  REQUIRE(outcome(dev.open("/dev/video0")) == "ok");
  SECTION("one buffer") {
    t.after_ioctl = [](unsigned long req, void* a) {
      auto* rb = static_cast<v4l2_requestbuffers*>(a);
      if (req == VIDIOC_REQBUFS && rb->count > 0) rb->count = 1;
    };
    CHECK(outcome(dev.start_streaming(4)) == "i/o error");
  }
  SECTION("mmap fails") {
    t.fail_mmap = true;
    CHECK(outcome(dev.start_streaming(4)) == "i/o error");
  }
  CHECK(emu.mapped_buffers() == 0);
  CHECK_FALSE(dev.streaming());
  CHECK(dev.buffer_count() == 0);
}

TEST_CASE("a device that vanishes: ENODEV on dequeue, held frames stay readable, reopen once it is back") {
  Rig r;
  r.start();
  hal::VideoFrame held;
  REQUIRE(outcome(r.dev.dequeue(held, 200 * kNsPerMs)) == "ok");
  r.emu.disconnect();
  hal::VideoFrame f;
  CHECK(outcome(r.dev.dequeue(f, 100 * kNsPerMs)) == "unavailable");
  CHECK(r.dev.last_errno() == ENODEV);
  CHECK(held.data[0] == 1);  // the mapping outlives the device (ASan would see a use after free)
  CHECK(outcome(r.dev.release(held.buffer_index)) == "ok");
  r.dev.close();
  CHECK(r.emu.mapped_buffers() == 0);
  CHECK(r.emu.open_fds() == 0);
  CHECK(outcome(r.dev.open("/dev/video0")) == "not found");
  r.emu.reconnect();
  r.start();
  REQUIRE(outcome(r.dev.dequeue(f, 200 * kNsPerMs)) == "ok");
  CHECK(f.sequence == 0);
}

TEST_CASE("a failed call's error names the device and the call with the errno text") {
  Rig r;
  r.start();
  r.emu.disconnect();
  hal::VideoFrame f;
  const hal::kit::Result<bool> got = r.dev.dequeue(f, 100 * kNsPerMs);
  REQUIRE_FALSE(got.ok());
  CHECK(got.error().where() == "/dev/video0");
  CHECK(got.error().reason() == std::string("VIDIOC_DQBUF: ") + std::strerror(ENODEV));
  const hal::kit::Status reopened = r.dev.open("/dev/video0");
  REQUIRE_FALSE(reopened.ok());
  CHECK(reopened.error().code() == hal::kit::Errc::not_found);
  CHECK(reopened.error().view().substr(0, 18) == "/dev/video0: open:");
}
