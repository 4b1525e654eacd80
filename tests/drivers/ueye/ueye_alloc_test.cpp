// Proves that the camera driver's step allocates nothing once streaming:
// dequeue, mean brightness, exposure control, hand-over, release and return,
// over a scripted device with static buffers (the global allocation functions
// of this program count every call).
#include <catch2/catch.hpp>

#include "drivers/ueye/ueye_camera.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace drivers::ueye;

namespace {

// A device whose frames come every 50 ms of the clock from four static
// buffers; darker than the target so exposure control keeps working.
class ScriptedDevice final : public hal::VideoDevice {
 public:
  explicit ScriptedDevice(hal::VirtualClock& c) : clock_(c) {}
  hal::kit::Status open(std::string_view) override {
    open_ = true;
    return {};
  }
  void close() noexcept override { open_ = streaming_ = false; }
  bool is_open() const noexcept override { return open_; }
  hal::kit::Status set_format(std::uint32_t w, std::uint32_t h, hal::VideoFormat& f) override {
    f = {w, h, w, w * h};
    return {};
  }
  hal::kit::Status set_frame_rate(double hz, double& a) override {
    a = hz;
    return {};
  }
  hal::kit::Status set_exposure(hal::TimeNs e) override {
    exposure = e;
    return {};
  }
  hal::kit::Status set_gain(std::int32_t) override { return {}; }
  hal::kit::Status start_streaming(std::uint32_t) override {
    streaming_ = true;
    next_ = clock_.now() + kPeriod;
    return {};
  }
  hal::kit::Status restart_streaming() override { return {}; }
  hal::kit::Status stop_streaming() override { return {}; }
  hal::kit::Result<bool> dequeue(hal::VideoFrame& f, hal::TimeNs timeout) override {
    if (clock_.now() < next_) {
      if (next_ - clock_.now() > timeout) {
        clock_.advance_by(timeout);
        return false;
      }
      clock_.advance_to(next_);
    }
    std::uint32_t i = 0;
    while (i < 4 && held_[i]) ++i;
    if (i == 4) return false;
    held_[i] = true;
    // Brightness grows with exposure: 10 grey levels per ms.
    const auto level = static_cast<std::uint8_t>(std::min<hal::TimeNs>(255, exposure / 100'000));
    std::fill(buffers_[i].begin(), buffers_[i].end(), level);
    f = hal::VideoFrame{buffers_[i].data(), 752 * 480, 752, 480, 752, next_, seq_++, 0, i, false};
    next_ += kPeriod;
    return true;
  }
  hal::kit::Status release(std::uint32_t i) override {
    held_[i] = false;
    return {};
  }
  bool streaming() const noexcept override { return streaming_; }
  std::uint32_t buffer_count() const noexcept override { return 4; }
  std::uint32_t buffers_held() const noexcept override { return 0; }
  std::uint64_t dropped_frames() const noexcept override { return 0; }
  hal::TimeNs exposure = hal::kNsPerMs;

 private:
  static constexpr hal::TimeNs kPeriod = 50 * hal::kNsPerMs;
  hal::VirtualClock& clock_;
  bool open_ = false, streaming_ = false;
  hal::TimeNs next_ = 0;
  std::uint32_t seq_ = 0;
  std::array<bool, 4> held_{};
  static inline std::array<std::array<std::uint8_t, 752 * 480>, 4> buffers_{};
};

}  // namespace

TEST_CASE("the camera's step allocates nothing while it streams, controls exposure and hands frames over") {
  hal::VirtualClock clock(hal::kNsPerS);
  ScriptedDevice dev(clock);
  CameraConfig cfg;
  cfg.initial.exposure = hal::kNsPerMs;
  UeyeCamera camera(dev, clock, cfg);
  camera.step(UeyeCamera::kPollSlice);  // start-up: open and configure
  REQUIRE(camera.state() == CameraState::streaming);
  const test_support::AllocationCounter allocations;
  std::uint64_t taken = 0;
  for (int i = 0; i < 400; ++i) {
    camera.step(UeyeCamera::kPollSlice);
    while (auto f = camera.take_frame()) ++taken;  // each handle is released at the end of the loop body
  }
  const std::size_t allocated = allocations.count();
  CHECK(allocated == 0);
  CHECK(taken == camera.counters().frames_delivered);
  CHECK(taken > 100);
  CHECK(camera.counters().exposure_changes >= 2);  // the controller ran
  CHECK(camera.counters().consumer_full == 0);
}
