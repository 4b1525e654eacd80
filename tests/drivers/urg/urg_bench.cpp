// SCIP codec decode throughput, and the URG driver's CPU cost at 10 scans/s
// against the emulator (which runs in a child process, so getrusage counts
// only the driver).
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "drivers/urg/scip_codec.hpp"
#include "drivers/urg/urg_driver.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

using namespace drivers::urg;

namespace {
std::string md_reply(std::uint32_t stamp) {
  std::string data;
  char v[3];
  for (int s = 44; s <= 725; ++s) {
    scip_encode(static_cast<std::uint32_t>(500 + s * 7), 3, v);
    data.append(v, 3);
  }
  char ts[4];
  scip_encode(stamp, 4, ts);
  std::string out = "MD0044072501000\n99b\n" + std::string(ts, 4) + scip_sum(std::string_view(ts, 4)) + "\n";
  for (std::size_t i = 0; i < data.size(); i += 64) {
    const std::string l = data.substr(i, 64);
    out += l + scip_sum(l) + "\n";
  }
  return out + "\n";
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}
}  // namespace

static void BM_ScipDecodeScan(benchmark::State& state) {
  std::string stream;
  for (int k = 0; k < 10; ++k) stream += md_reply(static_cast<std::uint32_t>(100 * k));
  ScipDecoder d;
  d.expect_echo("MD0044072501000");
  std::uint32_t values[800];
  std::int64_t scans = 0;
  for (auto _ : state) {
    for (const char c : stream) {
      if (d.feed(static_cast<std::uint8_t>(c)) == ScipEvent::reply) {
        benchmark::DoNotOptimize(scip_decode_values(d.reply().data_view(), 3, values, 800));
        ++scans;
      }
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(stream.size()));
  state.counters["scans/s"] = benchmark::Counter(static_cast<double>(scans), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScipDecodeScan);

static void BM_UrgDriverCpuAt10Hz(benchmark::State& state) {
  const std::string link = "/tmp/mav_urg_bench_" + std::to_string(::getpid());
  for (auto _ : state) {
    const pid_t child = fork();
    if (child == 0) {
      hal::sim::UrgEmulatorConfig c;
      c.link_path = link;
      hal::sim::UrgEmulator emu(c, [](std::uint64_t k, std::uint16_t* v, std::size_t n) {
        for (std::size_t s = 0; s < n; ++s) v[s] = static_cast<std::uint16_t>(300 + (s * 5 + k) % 5000);
      });
      if (emu.start() != 0) _exit(1);
      for (;;) pause();  // until killed
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    hal::posix::MonotonicClock clock;
    hal::posix::PosixSerialPort port;
    hal::SpscRing<msg::LaserScan> ring(64);
    UrgDriverConfig dc;
    dc.path = link;
    UrgDriver driver(port, clock, dc, ring);
    driver.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // through the handshake
    const double cpu0 = cpu_seconds();
    const std::uint64_t scans0 = driver.status().scans;
    const auto t0 = std::chrono::steady_clock::now();
    msg::LaserScan s;
    while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
      while (ring.try_pop(s)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    const std::uint64_t scans = driver.status().scans - scans0;
    driver.stop();
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    state.counters["cpu_%"] = 100.0 * cpu / wall;
    state.counters["scans/s"] = static_cast<double>(scans) / wall;
    state.counters["cpu_us/scan"] = scans > 0 ? cpu * 1e6 / static_cast<double>(scans) : 0.0;
  }
}
BENCHMARK(BM_UrgDriverCpuAt10Hz)->Iterations(1)->Unit(benchmark::kSecond);

// Lockstep: one simulated second (1000 ticks of 1 ms: emulator step, driver
// step(0)) per iteration, no thread, no pty. sim_s_per_s = simulated seconds
// per CPU second, emulator included (it builds each scan as strings).
static void BM_UrgLockstepSimulatedSecond(benchmark::State& state) {
  hal::VirtualClock clock{0};
  hal::sim::SerialLink link{clock, "/dev/sim/urg"};
  hal::SpscRing<msg::LaserScan> ring{16};
  hal::sim::UrgEmulator emu{hal::sim::UrgEmulatorConfig{}, [](std::uint64_t k, std::uint16_t* v, std::size_t n) {
                              for (std::size_t s = 0; s < n; ++s) v[s] = static_cast<std::uint16_t>(500 + s * 5 + k % 10);
                            }};
  UrgDriverConfig config;
  config.path = "/dev/sim/urg";
  UrgDriver driver{link.host(), clock, config, ring};
  if (emu.attach(link.device(), clock.now()) != 0) {
    state.SkipWithError("attach failed");
    return;
  }
  msg::LaserScan scan;
  std::uint64_t scans = 0;
  for (auto _ : state) {
    for (int i = 0; i < 1000; ++i) {
      clock.advance_by(hal::kNsPerMs);
      emu.step(clock.now());
      driver.step(0);
      while (ring.try_pop(scan)) ++scans;
    }
  }
  state.counters["scans_per_sim_s"] = static_cast<double>(scans) / static_cast<double>(state.iterations());
  state.counters["sim_s_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_UrgLockstepSimulatedSecond)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
