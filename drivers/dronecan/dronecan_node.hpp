#pragma once
// A minimal DroneCAN node on hal::CanBus: sends its NodeStatus at 1 Hz,
// receives power.BatteryInfo and range_sensor.Measurement (multi-frame,
// checked by the reassembler), tracks which nodes are online from their
// NodeStatus (offline after 3 s of silence), and reopens the bus when it goes
// away. Samples leave through SPSC rings; counters are atomics readable from
// any thread.
//
// The one driver shape (drivers/README.md): step(wait) from the caller's own
// loop (step(0) in lockstep: deterministic with a virtual clock and the
// virtual bus), or start()/stop() for a DriverThread that blocks on the bus at
// most kPollSlice at a time, so stop() returns within about that.
// driver_status() gives the common snapshot every driver gives.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "drivers/driver_status.hpp"
#include "drivers/driver_thread.hpp"
#include "drivers/dronecan/dronecan_codec.hpp"
#include "hal/can_bus.hpp"
#include "hal/clock.hpp"
#include "hal/msg/can_sensors.hpp"
#include "hal/spsc_ring.hpp"

namespace drivers::dronecan {

struct NodeConfig {
  std::string interface_name = "can0";
  std::uint8_t node_id = 100;
  std::uint8_t status_priority = 24;
  hal::TimeNs status_period = hal::kNsPerS;
  hal::TimeNs offline_after = 3 * hal::kNsPerS;
  hal::TimeNs transfer_timeout = TransferReassembler::kDefaultTimeout;
  hal::TimeNs reopen_period = 500 * hal::kNsPerMs;
  std::size_t ring_capacity = 64;  // power of two
};

struct NodeCounters {
  std::atomic<std::uint64_t> frames_received{0};
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> send_errors{0};
  std::atomic<std::uint64_t> transfers{0};
  std::atomic<std::uint64_t> node_status_received{0};
  std::atomic<std::uint64_t> battery_samples{0};
  std::atomic<std::uint64_t> range_samples{0};
  std::atomic<std::uint64_t> samples_dropped{0};  // a ring was full
  std::atomic<std::uint64_t> nodes_went_offline{0};
  std::atomic<std::uint64_t> bus_errors{0};
  std::atomic<std::uint64_t> bus_opens{0};
  std::array<std::atomic<std::uint64_t>, kRejectReasonCount> rejected{};
  std::uint64_t rejects(RejectReason r) const noexcept {
    return rejected[static_cast<std::size_t>(r)].load(std::memory_order_relaxed);
  }
};

class DronecanNode {
 public:
  static constexpr hal::TimeNs kPollSlice = 20 * hal::kNsPerMs;

  DronecanNode(hal::CanBus& bus, hal::Clock& clock, NodeConfig config);
  ~DronecanNode();
  DronecanNode(const DronecanNode&) = delete;
  DronecanNode& operator=(const DronecanNode&) = delete;

  // One pass: (re)open the bus if needed, send NodeStatus when due, wait up to
  // `wait` for a frame and then drain what is there, check offline timeouts.
  void step(hal::TimeNs wait);
  // Its own thread: step(kPollSlice) until stop().
  void start() { thread_.start([this] { step(kPollSlice); }, "dronecan driver"); }
  void stop() { thread_.stop(); }
  bool running() const noexcept { return thread_.running(); }

  // Our own health and mode, as sent in NodeStatus (any thread).
  void set_health(Health h) noexcept { health_.store(static_cast<std::uint8_t>(h), std::memory_order_relaxed); }
  void set_mode(Mode m) noexcept { mode_.store(static_cast<std::uint8_t>(m), std::memory_order_relaxed); }

  hal::SpscRing<msg::BatteryInfoSample>& battery_samples() noexcept { return battery_; }
  hal::SpscRing<msg::RangeSample>& range_samples() noexcept { return range_; }
  const NodeCounters& counters() const noexcept { return counters_; }
  // The common snapshot (any thread): published = battery + range samples.
  DriverStatus driver_status() const noexcept;
  bool node_online(std::uint8_t node_id) const noexcept {
    return node_id <= kMaxNodeId && online_[node_id].load(std::memory_order_acquire);
  }
  // The last NodeStatus health heard from a node (meaningful while online).
  Health node_health(std::uint8_t node_id) const noexcept {
    return static_cast<Health>(node_id <= kMaxNodeId ? health_of_[node_id].load(std::memory_order_relaxed) : 0);
  }
  const NodeConfig& config() const noexcept { return config_; }

 private:
  void handle(const hal::CanFrame& frame);
  void handle_transfer(const Transfer& t);
  void send_status(hal::TimeNs now);
  void check_offline(hal::TimeNs now);
  void count_reject(RejectReason r) noexcept;
  void bus_failed() noexcept;

  hal::CanBus& bus_;
  hal::Clock& clock_;
  NodeConfig config_;
  TransferReassembler reassembler_;
  hal::SpscRing<msg::BatteryInfoSample> battery_;
  hal::SpscRing<msg::RangeSample> range_;
  NodeCounters counters_;
  std::array<std::atomic<bool>, kMaxNodeId + 1> online_{};
  std::array<std::atomic<std::uint8_t>, kMaxNodeId + 1> health_of_{};
  std::array<hal::TimeNs, kMaxNodeId + 1> last_status_{};
  std::array<std::uint64_t, kRejectReasonCount> reassembler_seen_{};
  std::atomic<bool> bus_up_{false};
  alignas(8) std::atomic<hal::TimeNs> last_sample_ns_{0};
  RateMeter rate_;
  std::atomic<std::uint8_t> health_{0};
  std::atomic<std::uint8_t> mode_{0};
  hal::TimeNs started_ = 0;
  hal::TimeNs next_status_ = 0;
  hal::TimeNs next_open_ = 0;
  std::uint8_t status_transfer_id_ = 0;
  DriverThread thread_;  // last: joined before the rest goes
};

}  // namespace drivers::dronecan
