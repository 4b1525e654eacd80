// DroneCAN: decode throughput of the codec, and the CPU cost of the node at
// its nominal traffic (battery 10 Hz, rangefinder 20 Hz, NodeStatus 1 Hz from
// each, ours out at 1 Hz).
#include <benchmark/benchmark.h>

#include <vector>

#include "drivers/dronecan/dronecan_node.hpp"
#include "hal/sim/emulators/dronecan/dronecan_device_emulator.hpp"
#include "hal/sim/emulators/dronecan/virtual_can_bus.hpp"
#include "hal/virtual_clock.hpp"

using namespace drivers::dronecan;
namespace emu = hal::sim::emulators::dronecan;

namespace {

// One simulated second of the emulators' frames, as the node would receive them.
std::vector<hal::CanFrame> record_second() {
  hal::VirtualClock clock(0);
  hal::sim::VirtualCanBus bus("can0", clock, 4096);
  auto a = bus.endpoint(), b = bus.endpoint(), sniff = bus.endpoint();
  (void)sniff->open("can0");
  emu::BatteryEmulator battery(*a, clock, "can0", 20, [](hal::TimeNs) { return emu::BatteryState{}; });
  emu::RangefinderEmulator range(*b, clock, "can0", 21, [](hal::TimeNs) { return emu::RangeState{}; });
  std::vector<hal::CanFrame> frames;
  for (int i = 0; i < 200; ++i) {
    battery.step();
    range.step();
    hal::CanFrame f;
    while (sniff->receive(f, 0).value_or(false)) frames.push_back(f);
    clock.advance_by(5 * hal::kNsPerMs);
  }
  return frames;
}

std::size_t frame_bytes(const std::vector<hal::CanFrame>& v) {
  std::size_t n = 0;
  for (const auto& f : v) n += f.len;
  return n;
}

constexpr TransferReassembler::Subscription kSubs[] = {
    {kNodeStatusId, kNodeStatusSignature},
    {kBatteryInfoId, kBatteryInfoSignature},
    {kRangeMeasurementId, kRangeMeasurementSignature},
};

// Frames -> reassembled transfers -> decoded messages. Bytes are CAN data bytes.
void BM_DronecanDecodeFrames(benchmark::State& state) {
  const auto frames = record_second();
  hal::TimeNs shift = 0;
  std::uint64_t decoded = 0;
  for (auto _ : state) {
    TransferReassembler r(kSubs);
    for (hal::CanFrame f : frames) {
      f.timestamp += shift;
      Transfer t;
      RejectReason why{};
      if (r.accept(f, t, why) == TransferReassembler::Outcome::complete) {
        switch (t.data_type_id) {
          case kBatteryInfoId: decoded += decode_battery_info(t.bytes()).ok(); break;
          case kRangeMeasurementId: decoded += decode_range_measurement(t.bytes()).ok(); break;
          default: decoded += decode_node_status(t.bytes()).ok(); break;
        }
      }
    }
    shift += 10 * hal::kNsPerS;
    benchmark::DoNotOptimize(decoded);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * frame_bytes(frames)));
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * frames.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DronecanDecodeFrames);

// Payload decoding alone (BatteryInfo, the longest message).
void BM_DronecanDecodeBatteryPayload(benchmark::State& state) {
  BatteryInfo b;
  b.voltage = 16.0f;
  b.model_name_length = 11;
  std::array<std::uint8_t, BatteryInfo::kMaxSize> buf{};
  const std::size_t n = encode(b, buf);
  for (auto _ : state) {
    auto d = decode_battery_info({buf.data(), n});
    benchmark::DoNotOptimize(d);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_DronecanDecodeBatteryPayload);

// Replays the recorded second to the node, as the bus would deliver it.
class ReplayBus final : public hal::CanBus {
 public:
  explicit ReplayBus(const std::vector<hal::CanFrame>& f) : frames_(f) {}
  hal::kit::Status open(std::string_view) override {
    open_ = true;
    return {};
  }
  void close() noexcept override { open_ = false; }
  bool is_open() const noexcept override { return open_; }
  hal::kit::Status set_filters(std::span<const hal::CanFilter>) override { return {}; }
  hal::kit::Status send(const hal::CanFrame&, hal::TimeNs) override { return {}; }
  hal::kit::Result<bool> receive(hal::CanFrame& out, hal::TimeNs) override {
    if (next_ >= frames_.size() || frames_[next_].timestamp + offset_ > now_) return false;
    out = frames_[next_++];
    out.timestamp += offset_;
    return true;
  }
  void advance_to(hal::TimeNs now) { now_ = now; }
  void rewind(hal::TimeNs offset) {
    next_ = 0;
    offset_ = offset;
  }

 private:
  const std::vector<hal::CanFrame>& frames_;
  std::size_t next_ = 0;
  hal::TimeNs offset_ = 0;
  hal::TimeNs now_ = 0;
  bool open_ = false;
};

// One iteration = one simulated second of nominal traffic through the node,
// stepped every 5 ms; the time per iteration is the node's CPU per second.
// The emulators make each second's frames outside the timed region.
void BM_DronecanNodeSecondOfTraffic(benchmark::State& state) {
  hal::VirtualClock dev_clock(0);
  hal::sim::VirtualCanBus dev_bus("can0", dev_clock, 4096);
  auto a = dev_bus.endpoint(), b = dev_bus.endpoint(), sniff = dev_bus.endpoint();
  (void)sniff->open("can0");
  emu::BatteryEmulator battery(*a, dev_clock, "can0", 20, [](hal::TimeNs) { return emu::BatteryState{}; });
  emu::RangefinderEmulator range(*b, dev_clock, "can0", 21, [](hal::TimeNs) { return emu::RangeState{}; });
  std::vector<hal::CanFrame> frames;
  frames.reserve(512);
  hal::VirtualClock clock(0);
  ReplayBus bus(frames);
  DronecanNode node(bus, clock, NodeConfig{});
  for (auto _ : state) {
    state.PauseTiming();
    frames.clear();
    for (int i = 0; i < 200; ++i) {
      battery.step();
      range.step();
      hal::CanFrame f;
      while (sniff->receive(f, 0).value_or(false)) frames.push_back(f);
      dev_clock.advance_by(5 * hal::kNsPerMs);
    }
    bus.rewind(0);
    state.ResumeTiming();
    for (int i = 0; i < 200; ++i) {
      bus.advance_to(clock.now());
      node.step(0);
      msg::BatteryInfoSample bs;
      while (node.battery_samples().try_pop(bs)) benchmark::DoNotOptimize(bs);
      msg::RangeSample rs;
      while (node.range_samples().try_pop(rs)) benchmark::DoNotOptimize(rs);
      clock.advance_by(5 * hal::kNsPerMs);
    }
  }
  std::uint64_t rejected = 0;
  for (const auto& c : node.counters().rejected) rejected += c.load();
  state.counters["samples/iter"] = static_cast<double>(node.counters().battery_samples + node.counters().range_samples) /
                                   static_cast<double>(state.iterations());
  state.counters["rejected"] = static_cast<double>(rejected);
}
BENCHMARK(BM_DronecanNodeSecondOfTraffic)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
