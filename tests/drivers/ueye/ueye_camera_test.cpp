// The uEye driver over the V4L2 backend on the emulated camera: streaming at
// 20 Hz, zero-copy hand-over and buffer return, exposure control converging,
// and every fault (stall, disconnect, lost, corrupted, late frames, a lagging
// consumer) with its counter and the recovery after it.
#include <catch2/catch.hpp>
#include <set>
#include <vector>

#include "drivers/ueye/ueye_camera.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/video/v4l2_video_device.hpp"
#include "hal/sim/emulators/camera/v4l2_camera_emulator.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/support/outcome.hpp"

using test_support::outcome;

using namespace drivers::ueye;
namespace cam = hal::sim::emulators::camera;
using hal::kNsPerMs;
using hal::kNsPerS;

namespace {

constexpr hal::TimeNs kNsPerUs = hal::kNsPerUs;

// A flat scene (pixel = radiance * exposure[ms] * (1 + gain/50)) with the
// frame's sequence in pixel 0 and its exposure [100 us] in pixels 1-2.
cam::FrameSource tagged_scene(const double& radiance) {
  return [&radiance](const cam::CaptureSettings& s, std::span<std::uint8_t> img) {
    const double level = radiance * (static_cast<double>(s.exposure) / 1e6) * (1.0 + s.gain / 50.0);
    const auto v = static_cast<std::uint8_t>(level >= 255.0 ? 255 : level);
    std::fill(img.begin(), img.end(), v);
    const auto units = static_cast<std::uint32_t>(s.exposure / (100 * kNsPerUs));
    img[0] = static_cast<std::uint8_t>(s.sequence);
    img[1] = static_cast<std::uint8_t>(units & 0xFF);
    img[2] = static_cast<std::uint8_t>(units >> 8);
  };
}
struct Rig {
  double radiance = 20.0;  // grey levels per ms of exposure: 5 ms -> 100, on target
  hal::VirtualClock clock{50 * kNsPerS};
  cam::V4l2CameraEmulator emu{clock, "/dev/video0", tagged_scene(radiance)};
  hal::posix::V4l2VideoDevice dev{emu};
  CameraConfig cfg;
  std::unique_ptr<UeyeCamera> camera;
  std::vector<FrameView> seen;
  bool hold_all = false;
  std::vector<FrameHandle> held;

  explicit Rig(CameraConfig c = {}) : cfg(std::move(c)) { camera = std::make_unique<UeyeCamera>(dev, clock, cfg); }

  void run(hal::TimeNs duration) {
    const hal::TimeNs end = clock.now() + duration;
    while (clock.now() < end) {
      camera->step(UeyeCamera::kPollSlice);
      while (auto f = camera->take_frame()) {
        seen.push_back(f->view());
        REQUIRE(f->view().data[0] == static_cast<std::uint8_t>(f->view().sequence));
        if (hold_all) held.push_back(std::move(*f));
      }
    }
  }
  ~Rig() {
    held.clear();
    camera.reset();
  }
};

}  // namespace

TEST_CASE("the camera is configured to 752x480 grey at 20 Hz and streams frames 50 ms apart") {
  Rig r;
  r.run(kNsPerS + 10 * kNsPerMs);
  REQUIRE(r.seen.size() == 20);
  CHECK(r.emu.frame_rate() == 20.0);
  CHECK(r.camera->state() == CameraState::streaming);
  for (std::size_t i = 0; i < r.seen.size(); ++i) {
    CHECK(r.seen[i].width == 752);
    CHECK(r.seen[i].height == 480);
    CHECK(r.seen[i].sequence == i);
    if (i > 0) CHECK(r.seen[i].time - r.seen[i - 1].time == 50 * kNsPerMs);
  }
  CHECK(r.camera->counters().opens == 1);
  CHECK(r.camera->counters().dropped == 0);
}

TEST_CASE("frames are views onto the ring's buffers, and a held frame is never overwritten") {
  Rig r;
  r.run(200 * kNsPerMs);
  std::optional<FrameHandle> held;
  // Keep one frame while the stream goes on for two seconds.
  r.camera->step(UeyeCamera::kPollSlice);
  held = r.camera->take_frame();
  while (!held) {
    r.camera->step(UeyeCamera::kPollSlice);
    held = r.camera->take_frame();
  }
  const std::uint8_t* data = (*held)->data;
  const std::uint32_t seq = (*held)->sequence;
  r.seen.clear();
  r.run(2 * kNsPerS);
  CHECK(r.seen.size() >= 39);
  CHECK((*held)->data == data);
  CHECK(data[0] == static_cast<std::uint8_t>(seq));  // not refilled while held
  std::set<const std::uint8_t*> buffers;
  for (const FrameView& v : r.seen) buffers.insert(v.data);
  CHECK(buffers.size() <= r.cfg.buffer_count - 1);  // the held one is out of the ring
  CHECK(buffers.count(data) == 0);
  // Released, the buffer goes back into the ring and is filled again.
  held->release();
  r.seen.clear();
  r.run(500 * kNsPerMs);
  bool reused = false;
  for (const FrameView& v : r.seen) reused = reused || v.data == data;
  CHECK(reused);
}

TEST_CASE("a consumer holding every frame starves the ring - releasing them restarts the flow, gaps counted") {
  CameraConfig c;
  c.buffer_count = 3;
  c.stall_periods = 1000;  // keep stall recovery out of this test
  Rig r(c);
  r.hold_all = true;
  r.run(kNsPerS);
  CHECK(r.seen.size() == 3);
  const auto lost = r.emu.counters().no_buffer;
  CHECK(lost >= 15);
  r.hold_all = false;
  r.held.clear();  // releases all three
  r.run(200 * kNsPerMs);
  CHECK(r.seen.size() > 3);
  CHECK(r.camera->counters().dropped == r.emu.counters().no_buffer);
}

TEST_CASE("exposure control brings a dark or a bright scene to the target and tags frames with their exposure") {
  CameraConfig c;
  SECTION("dark: longer exposure") {
    Rig r(c);
    r.radiance = 8.0;  // 5 ms -> 40; the target 100 needs 12.5 ms
    r.run(3 * kNsPerS);
    const FrameView& last = r.seen.back();
    CHECK(last.mean_brightness == Approx(100.0).epsilon(0.08));
    CHECK(r.camera->exposure().exposure == Approx(12.5e6).epsilon(0.08));
    CHECK(r.camera->exposure().gain == 0);
    CHECK(r.camera->counters().exposure_changes >= 2);
  }
  SECTION("very dark: exposure at its 20 ms limit, then gain") {
    Rig r(c);
    r.radiance = 2.5;  // 20 ms -> 50: gain must double it (gain 50)
    r.run(4 * kNsPerS);
    CHECK(r.camera->exposure().exposure == 20 * kNsPerMs);
    CHECK(r.camera->exposure().gain == Approx(50).margin(5));
    CHECK(r.seen.back().mean_brightness == Approx(100.0).epsilon(0.08));
  }
  SECTION("saturated: shorter exposure") {
    Rig r(c);
    r.radiance = 200.0;  // 5 ms -> 1000, clipped; target at 0.5 ms
    r.run(3 * kNsPerS);
    CHECK(r.camera->exposure().exposure == Approx(0.5e6).epsilon(0.1));
    CHECK(r.seen.back().mean_brightness == Approx(100.0).epsilon(0.08));
  }
}

TEST_CASE("a device without exposure controls, as vivid, streams on gain alone: brightness on target, frames flagged, counted per opening") {
  Rig r;
  r.emu.set_exposure_controls(false);  // the sensor keeps its own 10 ms
  r.radiance = 5.0;                    // 10 ms -> 50 at gain 0; the target 100 needs gain 50
  r.run(4 * kNsPerS);
  REQUIRE(r.seen.size() >= 70);
  CHECK(r.camera->state() == CameraState::streaming);
  CHECK_FALSE(r.camera->exposure_controlled());
  CHECK(r.camera->gain_controlled());
  CHECK(r.camera->exposure().exposure == CameraConfig{}.initial.exposure);  // never moved: nothing to move
  CHECK(r.camera->exposure().gain == Approx(50).margin(8));  // the 8 % deadband around the target: 42-58
  CHECK(r.emu.gain() == r.camera->exposure().gain);
  CHECK(r.emu.exposure() == 10 * kNsPerMs);
  CHECK(r.seen.back().mean_brightness == Approx(100.0).epsilon(0.08));
  CHECK_FALSE(r.seen.back().exposure_controlled);
  CHECK(r.seen.back().gain_controlled);
  CHECK(r.camera->counters().no_exposure_control == 1);
  CHECK(r.camera->driver_status().fault("no exposure control") == 1);
  CHECK(r.camera->counters().control_errors == 0);
  CHECK(r.camera->counters().open_failures == 0);

  // Each opening finds it again, and a device that has the control is used fully.
  r.emu.disconnect();
  r.run(300 * kNsPerMs);
  r.emu.reconnect();
  r.run(kNsPerS);
  CHECK(r.camera->counters().opens == 2);
  CHECK(r.camera->counters().no_exposure_control == 2);
  r.emu.set_exposure_controls(true);
  r.emu.disconnect();
  r.run(300 * kNsPerMs);
  r.emu.reconnect();
  r.run(2 * kNsPerS);
  CHECK(r.camera->counters().opens == 3);
  CHECK(r.camera->counters().no_exposure_control == 2);
  CHECK(r.camera->exposure_controlled());
  CHECK(r.seen.back().exposure_controlled);
}

TEST_CASE("each frame reports the exposure it was captured with") {
  Rig r;
  r.radiance = 8.0;
  std::size_t checked = 0;
  const hal::TimeNs end = r.clock.now() + 2 * kNsPerS;
  while (r.clock.now() < end) {
    r.camera->step(UeyeCamera::kPollSlice);
    while (auto f = r.camera->take_frame()) {
      const std::uint32_t units = f->view().data[1] | (f->view().data[2] << 8);
      CHECK(static_cast<hal::TimeNs>(units) * 100 * kNsPerUs == (f->view().exposure + 50 * kNsPerUs) / (100 * kNsPerUs) * 100 * kNsPerUs);
      ++checked;
    }
  }
  CHECK(checked >= 35);
  CHECK(r.camera->counters().exposure_changes >= 2);
}

TEST_CASE("a short stall is cured by restarting the stream - a long one by reopening the device") {
  Rig r;
  r.run(500 * kNsPerMs);
  SECTION("short") {
    r.emu.set_stalled(true);
    r.run(300 * kNsPerMs);  // 5 periods without a frame: restart at 250 ms
    r.emu.set_stalled(false);
    const std::size_t before = r.seen.size();
    r.run(500 * kNsPerMs);
    CHECK(r.camera->counters().stalls == 1);
    CHECK(r.camera->counters().stream_restarts == 1);
    CHECK(r.camera->counters().reopens == 0);
    CHECK(r.seen.size() - before >= 9);
  }
  SECTION("long") {
    r.emu.set_stalled(true);
    r.run(650 * kNsPerMs);  // restart at 250 ms, reopen at 500 ms
    r.emu.set_stalled(false);
    const std::size_t before = r.seen.size();
    r.run(500 * kNsPerMs);
    CHECK(r.camera->counters().stalls == 2);
    CHECK(r.camera->counters().stream_restarts == 1);
    CHECK(r.camera->counters().reopens == 1);
    CHECK(r.camera->counters().opens == 2);
    CHECK(r.seen.size() - before >= 8);
    CHECK(r.camera->state() == CameraState::streaming);
  }
}

TEST_CASE("a disconnected camera: frames held across it stay readable, reopen retried until it is back") {
  Rig r;
  r.run(300 * kNsPerMs);
  std::optional<FrameHandle> held;
  while (!held) {
    r.camera->step(UeyeCamera::kPollSlice);
    held = r.camera->take_frame();
  }
  const std::uint32_t seq = (*held)->sequence;
  r.emu.disconnect();
  r.run(200 * kNsPerMs);
  CHECK(r.camera->counters().device_lost == 1);
  CHECK(r.camera->state() == CameraState::draining);  // waits for the held frame
  CHECK((*held)->data[0] == static_cast<std::uint8_t>(seq));
  held->release();
  r.run(1200 * kNsPerMs);
  CHECK(r.camera->state() == CameraState::closed);
  CHECK(r.camera->counters().open_failures >= 2);  // retried every 500 ms
  CHECK(r.camera->last_error() == hal::kit::Errc::not_found);
  r.emu.reconnect();
  const std::size_t before = r.seen.size();
  r.run(kNsPerS);
  CHECK(r.camera->state() == CameraState::streaming);
  CHECK(r.camera->counters().opens == 2);
  CHECK(r.seen.size() - before >= 10);
  CHECK(r.emu.open_fds() == 1);
}

TEST_CASE("lost frames are counted as dropped - corrupted ones are counted and never handed out") {
  Rig r;
  r.run(200 * kNsPerMs);
  r.emu.lose_frames(3);
  r.emu.corrupt_frames(2);
  const std::size_t before = r.seen.size();
  r.run(kNsPerS);
  CHECK(r.camera->counters().dropped == 3);
  CHECK(r.camera->counters().corrupted == 2);
  CHECK(r.seen.size() - before == 20 - 3 - 2);
  // The common snapshot says the same.
  const drivers::DriverStatus d = r.camera->driver_status();
  CHECK(d.driver == "ueye");
  CHECK(d.state == "streaming");
  CHECK(d.connected);
  CHECK(d.fault("dropped") == 3);
  CHECK(d.fault("corrupted") == 2);
  CHECK(d.total_faults() == 5);
  CHECK(d.published == r.seen.size());
  CHECK(d.last_message_ns == r.seen.back().time);
  CHECK(d.rate_hz == Approx(15.0).margin(1.0));  // 20 Hz less the 5 lost in the last second
}

TEST_CASE("a late frame keeps its capture time") {
  Rig r;
  r.run(200 * kNsPerMs);
  r.emu.deliver_late(1, 30 * kNsPerMs);
  r.run(300 * kNsPerMs);
  for (std::size_t i = 1; i < r.seen.size(); ++i) CHECK(r.seen[i].time - r.seen[i - 1].time == 50 * kNsPerMs);
}

TEST_CASE("a consumer that does not keep up loses the newest frames, counted, and the stream goes on") {
  Rig r;
  for (int i = 0; i < 60; ++i) r.camera->step(UeyeCamera::kPollSlice);  // nobody takes frames
  CHECK(r.camera->counters().frames_delivered == r.cfg.ring_capacity);
  CHECK(r.camera->counters().consumer_full == r.camera->counters().frames - r.cfg.ring_capacity);
  CHECK(r.camera->counters().frames >= 10);
  CHECK(r.camera->counters().dropped == 0);
}

namespace {
class WaitRecorder final : public hal::VideoDevice {
 public:
  explicit WaitRecorder(hal::VideoDevice& d) : d_(d) {}
  hal::kit::Status open(std::string_view p) override { return d_.open(p); }
  void close() noexcept override { d_.close(); }
  bool is_open() const noexcept override { return d_.is_open(); }
  hal::kit::Status set_format(std::uint32_t w, std::uint32_t h, hal::VideoFormat& f) override { return d_.set_format(w, h, f); }
  hal::kit::Status set_frame_rate(double hz, double& a) override { return d_.set_frame_rate(hz, a); }
  hal::kit::Status set_exposure(hal::TimeNs e) override { return d_.set_exposure(e); }
  hal::kit::Status set_gain(std::int32_t g) override { return d_.set_gain(g); }
  hal::kit::Status start_streaming(std::uint32_t n) override { return d_.start_streaming(n); }
  hal::kit::Status restart_streaming() override { return d_.restart_streaming(); }
  hal::kit::Status stop_streaming() override { return d_.stop_streaming(); }
  hal::kit::Result<bool> dequeue(hal::VideoFrame& f, hal::TimeNs t) override {
    if (t > longest.load()) longest.store(t);
    return d_.dequeue(f, t);
  }
  hal::kit::Status release(std::uint32_t i) override { return d_.release(i); }
  bool streaming() const noexcept override { return d_.streaming(); }
  std::uint32_t buffer_count() const noexcept override { return d_.buffer_count(); }
  std::uint32_t buffers_held() const noexcept override { return d_.buffers_held(); }
  std::uint64_t dropped_frames() const noexcept override { return d_.dropped_frames(); }
  std::atomic<hal::TimeNs> longest{0};

 private:
  hal::VideoDevice& d_;
};
}  // namespace

TEST_CASE("the camera thread hands frames to another thread and never blocks longer than its poll slice") {
  hal::posix::MonotonicClock clock;
  double radiance = 20.0;
  cam::V4l2CameraEmulator emu{clock, "/dev/video0", tagged_scene(radiance)};
  hal::posix::V4l2VideoDevice dev{emu};
  WaitRecorder rec(dev);
  CameraConfig c;
  c.frame_rate_hz = 50.0;
  UeyeCamera camera(rec, clock, c);
  camera.start();
  int frames = 0;
  for (int i = 0; i < 300 && frames < 5; ++i) {
    clock.sleep_until(clock.now() + 5 * kNsPerMs);
    while (auto f = camera.take_frame()) {
      CHECK(f->view().data[0] == static_cast<std::uint8_t>(f->view().sequence));
      ++frames;
    }
  }
  camera.stop();
  CHECK_FALSE(camera.running());
  CHECK(frames >= 5);
  CHECK(rec.longest.load() <= UeyeCamera::kPollSlice);
  CHECK(rec.longest.load() > 0);
}
