// Cost of the real-time core's primitives (Google Benchmark).
#include <benchmark/benchmark.h>

#include <cstdint>

#include "hal/latency_histogram.hpp"
#include "hal/rate_executive.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/triple_buffer.hpp"
#include "hal/virtual_clock.hpp"

namespace {

struct Sample {
  std::int64_t t;
  double v[6];
};

void BM_SpscRingPushPop(benchmark::State& state) {
  hal::SpscRing<Sample> ring(1024);
  Sample s{};
  for (auto _ : state) {
    ring.try_push(s);
    ring.try_pop(s);
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_SpscRingPushPop);

void BM_TripleBufferWriteRead(benchmark::State& state) {
  hal::TripleBuffer<Sample> buf;
  Sample s{};
  for (auto _ : state) {
    s.t++;
    buf.write(s);
    benchmark::DoNotOptimize(buf.read());
  }
}
BENCHMARK(BM_TripleBufferWriteRead);

void BM_LatencyHistogramRecord(benchmark::State& state) {
  hal::LatencyHistogram h;
  hal::TimeNs v = 1;
  benchmark::DoNotOptimize(&h);
  for (auto _ : state) {
    h.record(v);
    benchmark::ClobberMemory();
    v = (v * 1103515245 + 12345) & 0xFFFFFF;
  }
  benchmark::DoNotOptimize(h.count());
}
BENCHMARK(BM_LatencyHistogramRecord);

void BM_LatencyHistogramP99(benchmark::State& state) {
  hal::LatencyHistogram h;
  for (hal::TimeNs v = 0; v < 100000; ++v) h.record(v * 37 % 5'000'000);
  for (auto _ : state) benchmark::DoNotOptimize(h.percentile(0.99));
}
BENCHMARK(BM_LatencyHistogramP99);

// The executive's own overhead per cycle (virtual clock: no sleeping).
void BM_RateExecutiveCycle(benchmark::State& state) {
  hal::VirtualClock clock;
  hal::RateExecutive exec("bench", clock, hal::period_from_hz(200));
  std::uint64_t n = 0;
  exec.add_step("count", [&](const hal::Tick&) { ++n; });
  for (auto _ : state) exec.run(1);
  benchmark::DoNotOptimize(n);
}
BENCHMARK(BM_RateExecutiveCycle);

}  // namespace

BENCHMARK_MAIN();
