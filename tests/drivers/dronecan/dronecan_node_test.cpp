// The DroneCAN node against the battery and rangefinder emulators on the
// virtual bus (and once over the SocketCAN backend on the fake kernel):
// samples and their times, our NodeStatus, every emulator fault with its
// counter and the recovery after it, offline detection, a bus that goes down.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "drivers/dronecan/dronecan_node.hpp"
#include "hal/posix/can/socket_can_bus.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/sim/emulators/dronecan/dronecan_device_emulator.hpp"
#include "hal/sim/emulators/dronecan/virtual_can_bus.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/hal/posix/can/fake_can_kernel.hpp"
#include "tests/support/outcome.hpp"

using test_support::outcome;

using namespace drivers::dronecan;
namespace emu = hal::sim::emulators::dronecan;
using hal::kNsPerMs;
using hal::kNsPerS;

namespace {

constexpr std::uint8_t kBatteryNode = 20;
constexpr std::uint8_t kRangeNode = 21;

struct World {
  hal::VirtualClock clock{10 * kNsPerS};
  hal::sim::VirtualCanBus bus{"can0", clock};
  std::unique_ptr<hal::sim::VirtualCanBus::Endpoint> node_ep = bus.endpoint();
  std::unique_ptr<hal::sim::VirtualCanBus::Endpoint> battery_ep = bus.endpoint();
  std::unique_ptr<hal::sim::VirtualCanBus::Endpoint> range_ep = bus.endpoint();
  emu::BatteryState battery_state;
  emu::RangeState range_state;
  emu::BatteryEmulator battery{*battery_ep, clock, "can0", kBatteryNode, [this](hal::TimeNs) { return battery_state; }};
  emu::RangefinderEmulator range{*range_ep, clock, "can0", kRangeNode, [this](hal::TimeNs) { return range_state; }};
  DronecanNode node{*node_ep, clock, NodeConfig{}};
  std::vector<msg::BatteryInfoSample> batteries;
  std::vector<msg::RangeSample> ranges;

  // Runs the world for `duration` in 5 ms ticks; the node never waits.
  void run(hal::TimeNs duration) {
    const hal::TimeNs end = clock.now() + duration;
    while (clock.now() < end) {
      node.step(0);  // first, so that it is open before the devices' first frames
      battery.step();
      range.step();
      msg::BatteryInfoSample b;
      while (node.battery_samples().try_pop(b)) batteries.push_back(b);
      msg::RangeSample r;
      while (node.range_samples().try_pop(r)) ranges.push_back(r);
      clock.advance_by(5 * kNsPerMs);
    }
  }
};

}  // namespace

TEST_CASE("battery and range samples arrive with their values in SI units and their send times") {
  World w;
  w.battery_state.voltage = 15.2f;
  w.battery_state.current = 7.5f;
  w.battery_state.state_of_charge_pct = 64;
  w.range_state.range = 1.75f;
  const hal::TimeNs t0 = w.clock.now();
  w.run(kNsPerS);
  // 10 Hz battery and 20 Hz range for one second, from t0 on.
  CHECK(w.batteries.size() == 10);
  CHECK(w.ranges.size() == 20);
  REQUIRE(!w.batteries.empty());
  REQUIRE(!w.ranges.empty());
  const msg::BatteryInfoSample& b = w.batteries.front();
  CHECK(b.time == t0);
  CHECK(b.source_node == kBatteryNode);
  CHECK(b.voltage == Approx(15.2f).margin(0.01f));
  CHECK(b.current == 7.5f);
  CHECK(b.state_of_charge_pct == 64);
  CHECK(b.temperature == Approx(298.15f).margin(0.2f));
  CHECK(w.batteries[1].time == t0 + 100 * kNsPerMs);
  const msg::RangeSample& r = w.ranges.front();
  CHECK(r.valid());
  CHECK(r.range == 1.75f);
  CHECK(r.source_node == kRangeNode);
  CHECK(w.ranges[3].time == t0 + 150 * kNsPerMs);
  CHECK(w.node.node_online(kBatteryNode));
  CHECK(w.node.node_online(kRangeNode));
  CHECK_FALSE(w.node.node_online(33));
  CHECK(w.node.counters().rejected[0] == 0);
  std::uint64_t rejects = 0;
  for (const auto& c : w.node.counters().rejected) rejects += c.load();
  CHECK(rejects == 0);
}

TEST_CASE("a reading that is not valid keeps its reason and is never marked valid") {
  World w;
  w.range_state.reading_type = 3;  // too far
  w.range_state.range = 0.0f;
  w.run(100 * kNsPerMs);
  REQUIRE(!w.ranges.empty());
  CHECK_FALSE(w.ranges.front().valid());
  CHECK(w.ranges.front().validity == msg::RangeValidity::too_far);
}

TEST_CASE("the node sends its NodeStatus at 1 Hz with id, uptime and health on the wire") {
  World w;
  auto sniffer = w.bus.endpoint();
  REQUIRE(outcome(sniffer->open("can0")) == "ok");
  const hal::CanFilter status_only[] = {{static_cast<std::uint32_t>(kNodeStatusId) << 8, 0xFFFF00, true}};
  REQUIRE(outcome(sniffer->set_filters(status_only)) == "ok");
  w.node.set_health(Health::warning);
  w.run(3 * kNsPerS + 10 * kNsPerMs);
  std::vector<hal::CanFrame> ours;
  hal::CanFrame f;
  while (sniffer->receive(f, 0).value_or(false)) {
    if (f.id == message_can_id(24, kNodeStatusId, 100)) ours.push_back(f);
  }
  REQUIRE(ours.size() == 4);  // t = 0, 1, 2, 3 s
  for (std::size_t i = 0; i < ours.size(); ++i) {
    CHECK(ours[i].len == 8);
    CHECK(ours[i].data[7] == (0xC0 | i));  // single frame, transfer id counting up
    const auto s = decode_node_status({ours[i].data.data(), 7});
    REQUIRE(s.ok());
    CHECK(s->uptime_sec == i);
    CHECK(s->health == Health::warning);
  }
  CHECK(ours[1].timestamp - ours[0].timestamp == kNsPerS);
}

TEST_CASE("a corrupted CRC costs exactly that transfer and is counted as bad_crc") {
  World w;
  w.run(kNsPerS);
  const std::size_t before = w.batteries.size();
  w.battery.inject(emu::Fault::corrupt_crc);
  w.run(kNsPerS);
  CHECK(w.node.counters().rejects(RejectReason::bad_crc) == 1);
  CHECK(w.batteries.size() - before == 9);
  CHECK(w.battery.counters().faults_applied == 1);
  // The common snapshot says the same.
  const drivers::DriverStatus d = w.node.driver_status();
  CHECK(d.driver == "dronecan");
  CHECK(d.connected);
  CHECK(d.connects == 1);
  CHECK(d.codec_error("bad_crc") == 1);
  CHECK(d.total_codec_errors() == 1);
  CHECK(d.published == w.batteries.size() + w.ranges.size());
  CHECK(d.last_message_ns > 0);
  CHECK(d.rate_hz > 0.0);
}

TEST_CASE("a wrong toggle is caught by the toggle check - the next transfer gets through") {
  World w;
  w.range.inject(emu::Fault::wrong_toggle);
  w.run(kNsPerS);
  // Frames 2 and 3 of the transfer both disagree with the expected toggle.
  CHECK(w.node.counters().rejects(RejectReason::bad_toggle) == 2);
  CHECK(w.node.counters().rejects(RejectReason::interrupted_transfer) == 1);
  CHECK(w.ranges.size() == 19);
}

TEST_CASE("a lost middle frame is caught (toggle, then CRC on a long transfer) and costs one transfer") {
  World w;
  SECTION("a 3-frame range transfer") {
    w.range.inject(emu::Fault::lose_frame);
    w.run(kNsPerS);
    CHECK(w.node.counters().rejects(RejectReason::bad_toggle) == 1);
    CHECK(w.ranges.size() == 19);
  }
  SECTION("a 6-frame battery transfer: the frames after the gap line up again, the CRC does not") {
    w.battery.inject(emu::Fault::lose_frame);
    w.run(kNsPerS);
    CHECK(w.node.counters().rejects(RejectReason::bad_toggle) == 1);
    CHECK(w.node.counters().rejects(RejectReason::bad_crc) == 1);
    CHECK(w.batteries.size() == 9);
  }
}

TEST_CASE("a last frame that comes after the transfer timeout abandons the transfer") {
  hal::VirtualClock clock{10 * kNsPerS};
  hal::sim::VirtualCanBus bus{"can0", clock};
  auto node_ep = bus.endpoint();
  auto range_ep = bus.endpoint();
  // A slow rangefinder, so that nothing else from it comes before the late frame.
  emu::RangefinderEmulator range{*range_ep, clock, "can0", kRangeNode, [](hal::TimeNs) { return emu::RangeState{}; },
                                 3 * kNsPerS};
  range.set_late_by(1500 * kNsPerMs);
  DronecanNode node{*node_ep, clock, NodeConfig{}};
  range.inject(emu::Fault::late_frame);
  int samples = 0;
  for (int i = 0; i < 800; ++i) {  // 4 s
    node.step(0);
    range.step();
    msg::RangeSample r;
    while (node.range_samples().try_pop(r)) ++samples;
    clock.advance_by(5 * kNsPerMs);
  }
  CHECK(node.counters().rejects(RejectReason::transfer_timeout) == 1);
  CHECK(node.counters().rejects(RejectReason::missed_start) == 1);
  CHECK(samples == 1);  // the second transfer, at 3 s
}

TEST_CASE("a repeated transfer id is rejected as stale") {
  World w;
  w.run(500 * kNsPerMs);
  w.battery.inject(emu::Fault::repeat_transfer_id);
  w.run(500 * kNsPerMs);
  CHECK(w.node.counters().rejects(RejectReason::stale_transfer_id) == 1);
  CHECK(w.batteries.size() == 9);
}

TEST_CASE("a stalled node goes offline after 3 s, not before, and comes back when it speaks again") {
  World w;
  w.run(kNsPerS + 5 * kNsPerMs);
  REQUIRE(w.node.node_online(kBatteryNode));
  // Its last NodeStatus went out at t0 + 1 s; the stall starts at t0 + 1.005 s.
  w.battery.set_stalled(true);
  w.run(2900 * kNsPerMs);
  CHECK(w.node.node_online(kBatteryNode));
  w.run(300 * kNsPerMs);
  CHECK_FALSE(w.node.node_online(kBatteryNode));
  CHECK(w.node.node_online(kRangeNode));
  CHECK(w.node.counters().nodes_went_offline == 1);
  const std::size_t before = w.batteries.size();
  w.battery.set_stalled(false);
  w.run(kNsPerS);
  CHECK(w.node.node_online(kBatteryNode));
  CHECK(w.batteries.size() > before);
}

TEST_CASE("a disconnected device goes offline - after reconnecting its samples resume") {
  World w;
  w.run(kNsPerS);
  w.range.set_disconnected(true);
  w.run(4 * kNsPerS);
  CHECK_FALSE(w.node.node_online(kRangeNode));
  CHECK(w.node.counters().nodes_went_offline == 1);
  const std::size_t before = w.ranges.size();
  w.range.set_disconnected(false);
  w.run(kNsPerS);
  CHECK(w.node.node_online(kRangeNode));
  CHECK(w.ranges.size() - before == 20);
}

TEST_CASE("a bus that goes down is reopened by the node once it is back, and samples resume") {
  World w;
  w.run(kNsPerS);
  w.bus.set_link_up(false);
  w.run(kNsPerS);
  CHECK(w.node.counters().bus_errors >= 1);
  const std::size_t before = w.batteries.size();
  w.bus.set_link_up(true);
  w.run(2 * kNsPerS);
  CHECK(w.node.counters().bus_opens >= 2);
  CHECK(w.batteries.size() - before >= 15);
  CHECK(w.node.node_online(kBatteryNode));
}

TEST_CASE("a full sample ring drops the newest samples and counts them") {
  hal::VirtualClock clock{kNsPerS};
  hal::sim::VirtualCanBus bus{"can0", clock};
  auto a = bus.endpoint();
  auto b = bus.endpoint();
  emu::RangefinderEmulator range{*b, clock, "can0", kRangeNode, [](hal::TimeNs) { return emu::RangeState{}; }};
  NodeConfig cfg;
  cfg.ring_capacity = 8;
  DronecanNode node{*a, clock, cfg};
  for (int i = 0; i < 200; ++i) {  // 1 s: 20 samples
    node.step(0);
    range.step();
    clock.advance_by(5 * kNsPerMs);
  }
  CHECK(node.counters().range_samples == 20);
  CHECK(node.counters().samples_dropped == 12);
}

TEST_CASE("the node runs over the SocketCAN backend on the fake kernel, emulators on a second socket") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::VirtualClock clock{5 * kNsPerS};
  k.set_clocks(clock.now(), 1'600'000'000 * kNsPerS);
  hal::posix::SocketCanBus node_bus(k), dev_bus(k);
  emu::BatteryEmulator battery{dev_bus, clock, "can0", kBatteryNode, [](hal::TimeNs) { return emu::BatteryState{}; }};
  DronecanNode node{node_bus, clock, NodeConfig{}};
  int samples = 0;
  hal::TimeNs first = -1;
  for (int i = 0; i < 200; ++i) {
    node.step(0);
    battery.step();
    msg::BatteryInfoSample s;
    while (node.battery_samples().try_pop(s)) {
      if (first < 0) first = s.time;
      ++samples;
    }
    clock.advance_by(5 * kNsPerMs);
    k.advance(5 * kNsPerMs);
  }
  CHECK(samples == 10);
  CHECK(first == 5 * kNsPerS);
  CHECK(node.node_online(kBatteryNode));
  // Our NodeStatus reached the wire through the backend.
  int status_frames = 0;
  for (const can_frame& f : k.transmitted("can0")) {
    if (f.can_id == (message_can_id(24, kNodeStatusId, 100) | CAN_EFF_FLAG)) ++status_frames;
  }
  CHECK(status_frames == 1);
}

namespace {
// Records the longest wait the node asks of the bus.
class WaitRecorder final : public hal::CanBus {
 public:
  explicit WaitRecorder(hal::CanBus& inner) : inner_(inner) {}
  hal::kit::Status open(std::string_view n) override { return inner_.open(n); }
  void close() noexcept override { inner_.close(); }
  bool is_open() const noexcept override { return inner_.is_open(); }
  hal::kit::Status set_filters(std::span<const hal::CanFilter> f) override { return inner_.set_filters(f); }
  hal::kit::Status send(const hal::CanFrame& f, hal::TimeNs t) override {
    note(t);
    return inner_.send(f, t);
  }
  hal::kit::Result<bool> receive(hal::CanFrame& f, hal::TimeNs t) override {
    note(t);
    return inner_.receive(f, t);
  }
  hal::TimeNs longest() const { return longest_.load(); }

 private:
  void note(hal::TimeNs t) {
    if (t > longest_.load()) longest_.store(t);
  }
  hal::CanBus& inner_;
  std::atomic<hal::TimeNs> longest_{0};
};
}  // namespace

TEST_CASE("the node's thread never blocks longer than its poll slice, so stop() ends it promptly") {
  hal::posix::MonotonicClock clock;
  hal::sim::VirtualCanBus bus{"can0", clock};
  auto node_ep = bus.endpoint();
  auto dev_ep = bus.endpoint();
  WaitRecorder recorder(*node_ep);
  emu::RangefinderEmulator range{*dev_ep, clock, "can0", kRangeNode, [](hal::TimeNs) { return emu::RangeState{}; }};
  DronecanNode node{recorder, clock, NodeConfig{}};
  node.start();
  REQUIRE(node.running());
  int samples = 0;
  for (int i = 0; i < 100 && samples < 3; ++i) {
    range.step();
    clock.sleep_until(clock.now() + 10 * kNsPerMs);
    msg::RangeSample r;
    while (node.range_samples().try_pop(r)) ++samples;
  }
  const hal::TimeNs t0 = clock.now();
  node.stop();
  const hal::TimeNs stop_took = clock.now() - t0;
  CHECK_FALSE(node.running());
  CHECK(samples >= 3);
  CHECK(recorder.longest() <= DronecanNode::kPollSlice);
  CHECK(recorder.longest() > 0);
  INFO("stop() took " << stop_took / kNsPerMs << " ms (not asserted: wall clock)");
  SUCCEED();
}

TEST_CASE("the emulators' frexp half floats and table CRC agree with the codec's (a second method)") {
  for (float v = -70000.0f; v < 70000.0f; v += 13.37f) {
    REQUIRE(emu::half_from_float_frexp(v) == float16_from_float(v));
  }
  for (float v = -2.0f; v < 2.0f; v += 0.000731f) {
    REQUIRE(emu::half_from_float_frexp(v) == float16_from_float(v));
  }
  for (float v : {1e-7f, 3e-8f, 6.1e-5f, 65519.0f, 65520.0f}) {
    CHECK(emu::half_from_float_frexp(v) == float16_from_float(v));
  }
  std::array<std::uint8_t, 300> bytes{};
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 37 + 11);
  CHECK(emu::crc16_ccitt_false_table(bytes.data(), bytes.size(), 0xFFFF) == crc16_ccitt_false(bytes));
}
