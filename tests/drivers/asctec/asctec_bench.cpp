// AscTec codec decode throughput, and AsctecLink's CPU cost polling at 50 Hz
// against the emulator (in a child process, so getrusage counts only the link).
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "drivers/asctec/asctec_codec.hpp"
#include "drivers/asctec/asctec_link.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

using namespace drivers::asctec;

namespace {
void append_frame(std::vector<std::uint8_t>& out, std::uint8_t desc, std::size_t n) {
  std::vector<std::uint8_t> payload(n);
  for (std::size_t i = 0; i < n; ++i) payload[i] = static_cast<std::uint8_t>(i * 31 + desc);
  const std::uint16_t crc = asctec_crc(payload.data(), n);
  out.insert(out.end(), {'>', '*', '>', static_cast<std::uint8_t>(n), 0, desc});
  out.insert(out.end(), payload.begin(), payload.end());
  out.insert(out.end(), {static_cast<std::uint8_t>(crc), static_cast<std::uint8_t>(crc >> 8), '<', '#', '<'});
}
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}
}  // namespace

static void BM_AsctecDecode(benchmark::State& state) {
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 20; ++k) {
    append_frame(stream, kDescImuCalcData, kImuCalcDataSize);
    append_frame(stream, kDescLlStatus, kLlStatusSize);
    append_frame(stream, kDescRcData, kRcDataSize);
  }
  AsctecDecoder d;
  msg::AttitudeSample a;
  msg::ImuSample imu;
  msg::HeightSample h;
  for (auto _ : state) {
    for (const std::uint8_t b : stream) {
      for (AsctecEvent e = d.feed(b); e != AsctecEvent::none; e = d.next()) {
        if (e == AsctecEvent::frame && d.frame().descriptor == kDescImuCalcData) {
          benchmark::DoNotOptimize(parse_imu_calcdata(d.frame().payload.data(), d.frame().length, 0, a, imu, h));
        }
      }
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(stream.size()));
}
BENCHMARK(BM_AsctecDecode);

static void BM_AsctecLinkCpuAt50Hz(benchmark::State& state) {
  const std::string link = "/tmp/mav_asctec_bench_" + std::to_string(::getpid());
  for (auto _ : state) {
    const pid_t child = fork();
    if (child == 0) {
      hal::sim::AsctecEmulator emu(link, [](hal::TimeNs) { return hal::sim::AsctecVehicleState{}; });
      if (emu.start() != 0) _exit(1);
      for (;;) pause();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    hal::posix::MonotonicClock clock;
    hal::posix::PosixSerialPort port;
    hal::SpscRing<msg::AttitudeSample> att(256);
    hal::SpscRing<msg::ImuSample> imu(256);
    hal::SpscRing<msg::HeightSample> height(256);
    AsctecLinkConfig c;
    c.path = link;
    AsctecSinks sinks;
    sinks.attitude = &att;
    sinks.imu = &imu;
    sinks.height = &height;
    AsctecLink drv(port, clock, c, sinks);
    drv.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const double cpu0 = cpu_seconds();
    const std::uint64_t frames0 = drv.status().frames;
    const auto t0 = std::chrono::steady_clock::now();
    msg::AttitudeSample a;
    msg::ImuSample i;
    msg::HeightSample h;
    while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
      while (att.try_pop(a) || imu.try_pop(i) || height.try_pop(h)) {
      }
      drv.send_command(AttitudeCommand{});  // 20 commands/s with their acks
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    const std::uint64_t frames = drv.status().frames - frames0;
    drv.stop();
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    state.counters["cpu_%"] = 100.0 * cpu / wall;
    state.counters["frames/s"] = static_cast<double>(frames) / wall;
  }
}
BENCHMARK(BM_AsctecLinkCpuAt50Hz)->Iterations(1)->Unit(benchmark::kSecond);

// Lockstep: one simulated second (1000 ticks of 1 ms: emulator step, link
// step(0), a command every 20 ms) per iteration over a 115200-baud
// SerialLink, no thread, no pty. sim_s_per_s = simulated seconds per CPU
// second, emulator included.
static void BM_AsctecLockstepSimulatedSecond(benchmark::State& state) {
  hal::VirtualClock clock{0};
  hal::sim::SerialLink link{clock, "/dev/sim/asctec", 115200};
  hal::SpscRing<msg::AttitudeSample> attitude{64};
  hal::SpscRing<msg::ImuSample> imu{64};
  hal::SpscRing<msg::HeightSample> height{64};
  hal::sim::AsctecEmulator emu{"", [](hal::TimeNs) { return hal::sim::AsctecVehicleState{}; }};
  AsctecLinkConfig config;
  config.path = "/dev/sim/asctec";
  config.baud = 115200;
  AsctecLink link_driver{link.host(), clock, config, AsctecSinks{&attitude, &imu, &height}};
  if (emu.attach(link.device(), clock.now()) != 0) {
    state.SkipWithError("attach failed");
    return;
  }
  msg::AttitudeSample a;
  msg::ImuSample i;
  msg::HeightSample h;
  std::uint64_t samples = 0;
  for (auto _ : state) {
    for (int t = 0; t < 1000; ++t) {
      clock.advance_by(hal::kNsPerMs);
      emu.step(clock.now());
      if (t % 20 == 0) link_driver.send_command(AttitudeCommand{0.0, 0.0, 0.0, 0.5});
      link_driver.step(0);
      while (attitude.try_pop(a)) ++samples;
      while (imu.try_pop(i)) {
      }
      while (height.try_pop(h)) {
      }
    }
  }
  state.counters["imu_per_sim_s"] = static_cast<double>(samples) / static_cast<double>(state.iterations());
  state.counters["sim_s_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AsctecLockstepSimulatedSecond)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
