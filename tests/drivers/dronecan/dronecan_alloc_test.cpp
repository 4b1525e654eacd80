// Proves that the DroneCAN node's step allocates nothing after start-up: the
// global allocation functions of this program count every call, and a node
// fed a second of nominal traffic per cycle (reassembly, decoding, samples,
// NodeStatus out) must not move the count.
#include <catch2/catch.hpp>
#include <vector>

#include "drivers/dronecan/dronecan_node.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace drivers::dronecan;

namespace {

// Frames prepared up front; receive() hands out those due by the clock.
class PreparedBus final : public hal::CanBus {
 public:
  PreparedBus(const std::vector<hal::CanFrame>& f, const hal::Clock& c) : frames_(f), clock_(c) {}
  hal::kit::Status open(std::string_view) override {
    open_ = true;
    return {};
  }
  void close() noexcept override { open_ = false; }
  bool is_open() const noexcept override { return open_; }
  hal::kit::Status set_filters(std::span<const hal::CanFilter>) override { return {}; }
  hal::kit::Status send(const hal::CanFrame&, hal::TimeNs) override {
    ++sent;
    return {};
  }
  hal::kit::Result<bool> receive(hal::CanFrame& out, hal::TimeNs) override {
    if (next_ >= frames_.size() || frames_[next_].timestamp > clock_.now()) return false;
    out = frames_[next_++];
    return true;
  }
  int sent = 0;

 private:
  const std::vector<hal::CanFrame>& frames_;
  const hal::Clock& clock_;
  std::size_t next_ = 0;
  bool open_ = false;
};

}  // namespace

TEST_CASE("the node's step allocates nothing while it reassembles, decodes and publishes") {
  // 10 s of a battery (10 Hz, 5 frames) and a rangefinder (20 Hz, 3 frames).
  std::vector<hal::CanFrame> frames;
  std::uint8_t tid_b = 0, tid_r = 0;
  for (int ms = 0; ms < 10'000; ms += 50) {
    const hal::TimeNs t = static_cast<hal::TimeNs>(ms) * hal::kNsPerMs + hal::kNsPerS;
    std::array<std::uint8_t, kMaxTransferPayload> p{};
    std::array<hal::CanFrame, kMaxTransferFrames> out{};
    RangeMeasurement m;
    m.range = 1.0f;
    m.reading_type = RangeReadingType::valid_range;
    std::size_t n = encode(m, p);
    std::size_t k = split_transfer({16, kRangeMeasurementId, kRangeMeasurementSignature, 21, tid_r++}, {p.data(), n}, out);
    for (std::size_t i = 0; i < k; ++i) {
      out[i].timestamp = t;
      frames.push_back(out[i]);
    }
    if (ms % 100 == 0) {
      BatteryInfo b;
      b.voltage = 15.0f;
      n = encode(b, p);
      k = split_transfer({16, kBatteryInfoId, kBatteryInfoSignature, 20, tid_b++}, {p.data(), n}, out);
      for (std::size_t i = 0; i < k; ++i) {
        out[i].timestamp = t;
        frames.push_back(out[i]);
      }
    }
    tid_r &= 31;
    tid_b &= 31;
  }
  hal::VirtualClock clock(hal::kNsPerS);
  PreparedBus bus(frames, clock);
  DronecanNode node(bus, clock, NodeConfig{});
  node.step(0);  // start-up: opens the bus
  const test_support::AllocationCounter allocations;
  for (int i = 0; i < 2000; ++i) {  // 10 s in 5 ms steps
    node.step(0);
    msg::BatteryInfoSample b;
    while (node.battery_samples().try_pop(b)) {
    }
    msg::RangeSample r;
    while (node.range_samples().try_pop(r)) {
    }
    clock.advance_by(5 * hal::kNsPerMs);
  }
  const std::size_t allocated = allocations.count();
  CHECK(allocated == 0);
  CHECK(node.counters().range_samples == 200);
  CHECK(node.counters().battery_samples == 100);
  CHECK(bus.sent == 10);  // NodeStatus at 1, 2, ..., 10 s
}
