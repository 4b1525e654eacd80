// Cost of the MAVLink codec: encoding (unsigned and signed) and decoding a
// stream of frames (unsigned and signed, verified).
#include <benchmark/benchmark.h>

#include <vector>

#include "drivers/mavlink/mavlink_messages.hpp"

using namespace drivers::mavlink;

namespace {

Attitude attitude() {
  Attitude a;
  a.time_boot_ms = 123456;
  a.roll = 0.1f;
  a.pitch = -0.2f;
  a.yaw = 3.0f;
  a.rollspeed = 0.01f;
  a.pitchspeed = -0.02f;
  a.yawspeed = 0.5f;
  return a;
}

void BM_MavlinkEncodeAttitude(benchmark::State& state) {
  const bool sign = state.range(0) != 0;
  Signer s;
  s.key.fill(0x42);
  std::array<std::uint8_t, kMaxFrameBytes> out{};
  Attitude a = attitude();
  for (auto _ : state) {
    ++a.time_boot_ms;
    benchmark::DoNotOptimize(encode(a, FrameHeader{}, out.data(), out.size(), sign ? &s : nullptr));
    benchmark::ClobberMemory();
  }
  state.SetLabel(sign ? "signed" : "unsigned");
}
BENCHMARK(BM_MavlinkEncodeAttitude)->Arg(0)->Arg(1);

// A stream of every message, each frame decoded (and verified when signed);
// items are frames.
void BM_MavlinkDecodeStream(benchmark::State& state) {
  const bool sign = state.range(0) != 0;
  Signer s;
  s.key.fill(0x42);
  std::vector<std::uint8_t> stream(40 * kMaxFrameBytes);
  std::size_t n = 0, frames = 0;
  for_each_message_type([&](auto m) {
    decltype(m)::fields(m, [](auto& f) {
      using F = std::decay_t<decltype(f)>;
      if constexpr (std::is_arithmetic_v<F>) f = static_cast<F>(3);
    });
    n += encode(m, FrameHeader{}, stream.data() + n, stream.size() - n, sign ? &s : nullptr);
    ++frames;
  });
  std::size_t decoded = 0;
  for (auto _ : state) {
    MavlinkDecoder d;  // a fresh replay window each pass
    d.set_signing_key(s.key);
    for (std::size_t i = 0; i < n; ++i) {
      for (MavlinkEvent e = d.feed(stream[i]); e != MavlinkEvent::none; e = d.next()) {
        if (e == MavlinkEvent::frame) ++decoded;
      }
    }
  }
  if (decoded != frames * state.iterations()) state.SkipWithError("a frame was not decoded");
  state.SetItemsProcessed(static_cast<std::int64_t>(frames * state.iterations()));
  state.SetBytesProcessed(static_cast<std::int64_t>(n * state.iterations()));
  state.SetLabel(sign ? "signed" : "unsigned");
}
BENCHMARK(BM_MavlinkDecodeStream)->Arg(0)->Arg(1);

// Random bytes (STX among them): what a flood of noise costs per byte.
void BM_MavlinkDecodeGarbage(benchmark::State& state) {
  std::vector<std::uint8_t> noise(4096);
  std::uint32_t x = 12345;
  for (auto& b : noise) {
    x = x * 1664525u + 1013904223u;
    b = static_cast<std::uint8_t>(x >> 24);
  }
  MavlinkDecoder d;
  for (auto _ : state) {
    for (std::uint8_t b : noise) {
      for (MavlinkEvent e = d.feed(b); e != MavlinkEvent::none; e = d.next()) benchmark::DoNotOptimize(e);
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(noise.size() * state.iterations()));
}
BENCHMARK(BM_MavlinkDecodeGarbage);

}  // namespace

BENCHMARK_MAIN();
