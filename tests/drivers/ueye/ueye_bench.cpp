// The uEye driver's CPU cost per frame at its nominal 20 Hz over the V4L2
// backend and the emulated camera: dequeue, mean brightness, exposure step,
// hand-over to the consumer and the buffer's return. The emulator's frame
// source writes nothing, so the figure is the driver's, the backend's and the
// emulated kernel's bookkeeping (no pixel copy anywhere: zero copy).
#include <benchmark/benchmark.h>

#include "drivers/ueye/ueye_camera.hpp"
#include "hal/posix/video/v4l2_video_device.hpp"
#include "hal/sim/emulators/camera/v4l2_camera_emulator.hpp"
#include "hal/virtual_clock.hpp"

using namespace drivers::ueye;
namespace cam = hal::sim::emulators::camera;

namespace {

void BM_UeyeFrame(benchmark::State& state) {
  hal::VirtualClock clock(0);
  cam::V4l2CameraEmulator emu(clock, "/dev/video0", [](const cam::CaptureSettings&, std::span<std::uint8_t>) {});
  hal::posix::V4l2VideoDevice dev(emu);
  CameraConfig cfg;
  cfg.brightness_step = static_cast<std::uint32_t>(state.range(0));
  UeyeCamera camera(dev, clock, cfg);
  while (camera.state() != CameraState::streaming) camera.step(UeyeCamera::kPollSlice);
  const std::uint64_t before = camera.counters().frames;
  for (auto _ : state) {
    // Until one frame has been handed over and given back.
    for (;;) {
      camera.step(UeyeCamera::kPollSlice);
      if (auto f = camera.take_frame()) {
        benchmark::DoNotOptimize(f->view().mean_brightness);
        break;
      }
    }
  }
  state.counters["frames"] = static_cast<double>(camera.counters().frames - before);
}
BENCHMARK(BM_UeyeFrame)->Arg(8)->Arg(4)->Arg(1)->Unit(benchmark::kMicrosecond);

// Mean brightness alone on a 752x480 frame.
void BM_MeanBrightness(benchmark::State& state) {
  std::vector<std::uint8_t> img(752 * 480, 90);
  for (auto _ : state) {
    benchmark::DoNotOptimize(mean_brightness(img.data(), 752, 480, 752, static_cast<std::uint32_t>(state.range(0))));
  }
}
BENCHMARK(BM_MeanBrightness)->Arg(8)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
