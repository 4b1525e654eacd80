#include "drivers/dronecan/dronecan_node.hpp"

#include <utility>

namespace drivers::dronecan {

namespace {
constexpr TransferReassembler::Subscription kSubscriptions[] = {
    {kNodeStatusId, kNodeStatusSignature},
    {kBatteryInfoId, kBatteryInfoSignature},
    {kRangeMeasurementId, kRangeMeasurementSignature},
};
constexpr std::size_t kMaxFramesPerStep = 64;
}  // namespace

DronecanNode::DronecanNode(hal::CanBus& bus, hal::Clock& clock, NodeConfig config)
    : bus_(bus),
      clock_(clock),
      config_(std::move(config)),
      reassembler_(kSubscriptions, config_.transfer_timeout),
      battery_(config_.ring_capacity),
      range_(config_.ring_capacity) {
  started_ = clock_.now();
  next_status_ = started_;
  next_open_ = started_;
}

DronecanNode::~DronecanNode() { stop(); }

void DronecanNode::count_reject(RejectReason r) noexcept {
  counters_.rejected[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
}

DriverStatus DronecanNode::driver_status() const noexcept {
  DriverStatus s;
  const bool up = bus_up_.load(std::memory_order_relaxed);
  s.driver = "dronecan";
  s.state = up ? "open" : "closed";
  s.connected = up;
  s.connects = static_cast<std::uint32_t>(counters_.bus_opens.load(std::memory_order_relaxed));
  s.published = counters_.battery_samples.load(std::memory_order_relaxed) +
                counters_.range_samples.load(std::memory_order_relaxed);
  s.last_message_ns = last_sample_ns_.load(std::memory_order_relaxed);
  s.rate_hz = rate_.rate_hz();
  fill_counts(s.faults, s.fault_count,
              {{"bus error", &counters_.bus_errors},
               {"send error", &counters_.send_errors},
               {"ring full", &counters_.samples_dropped},
               {"node offline", &counters_.nodes_went_offline}});
  static_assert(kRejectReasonCount <= DriverStatus::kMaxReasons);
  for (std::size_t r = 0; r < kRejectReasonCount; ++r) {
    s.codec_errors[s.codec_error_count++] =
        NamedCount{to_string(static_cast<RejectReason>(r)), counters_.rejected[r].load(std::memory_order_relaxed)};
  }
  return s;
}

void DronecanNode::bus_failed() noexcept {
  counters_.bus_errors.fetch_add(1, std::memory_order_relaxed);
  bus_up_.store(false, std::memory_order_relaxed);
  bus_.close();
  next_open_ = clock_.now() + config_.reopen_period;
}

void DronecanNode::send_status(hal::TimeNs now) {
  NodeStatus s;
  s.uptime_sec = static_cast<std::uint32_t>((now - started_) / hal::kNsPerS);
  s.health = static_cast<Health>(health_.load(std::memory_order_relaxed) & 0x3);
  s.mode = static_cast<Mode>(mode_.load(std::memory_order_relaxed) & 0x7);
  std::array<std::uint8_t, NodeStatus::kSize> payload{};
  const std::size_t n = encode(s, payload);
  std::array<hal::CanFrame, 1> frames{};
  const TransferHeader h{config_.status_priority, kNodeStatusId, kNodeStatusSignature, config_.node_id,
                         status_transfer_id_};
  status_transfer_id_ = static_cast<std::uint8_t>((status_transfer_id_ + 1) & 0x1F);
  const std::size_t count = split_transfer(h, {payload.data(), n}, frames);
  for (std::size_t i = 0; i < count; ++i) {
    const hal::kit::Status sent = bus_.send(frames[i], 0);
    if (sent) {
      counters_.frames_sent.fetch_add(1, std::memory_order_relaxed);
    } else {
      counters_.send_errors.fetch_add(1, std::memory_order_relaxed);
      // The interface down or the bus closed: reopen; a full queue is only counted.
      const hal::kit::Errc why = sent.error().code();
      if (why == hal::kit::Errc::unavailable || why == hal::kit::Errc::failed_precondition) bus_failed();
      return;
    }
  }
}

void DronecanNode::check_offline(hal::TimeNs now) {
  for (std::size_t id = 0; id <= kMaxNodeId; ++id) {
    if (online_[id].load(std::memory_order_relaxed) && now - last_status_[id] > config_.offline_after) {
      online_[id].store(false, std::memory_order_release);
      counters_.nodes_went_offline.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void DronecanNode::handle_transfer(const Transfer& t) {
  counters_.transfers.fetch_add(1, std::memory_order_relaxed);
  switch (t.data_type_id) {
    case kNodeStatusId: {
      const auto d = decode_node_status(t.bytes());
      if (!d.ok()) return count_reject(RejectReason::bad_payload);
      counters_.node_status_received.fetch_add(1, std::memory_order_relaxed);
      last_status_[t.source_node] = t.timestamp;
      health_of_[t.source_node].store(static_cast<std::uint8_t>(d->health), std::memory_order_relaxed);
      // A node announcing itself offline is taken at its word.
      online_[t.source_node].store(d->mode != Mode::offline, std::memory_order_release);
      return;
    }
    case kBatteryInfoId: {
      const auto d = decode_battery_info(t.bytes());
      if (!d.ok()) return count_reject(RejectReason::bad_payload);
      const BatteryInfo& b = *d;
      msg::BatteryInfoSample s;
      s.time = t.timestamp;
      s.source_node = t.source_node;
      s.battery_id = b.battery_id;
      s.voltage = b.voltage;
      s.current = b.current;
      s.temperature = b.temperature;
      s.remaining_capacity_wh = b.remaining_capacity_wh;
      s.full_charge_capacity_wh = b.full_charge_capacity_wh;
      s.state_of_charge_pct = b.state_of_charge_pct;
      s.state_of_health_pct = b.state_of_health_pct;
      s.status_flags = b.status_flags;
      counters_.battery_samples.fetch_add(1, std::memory_order_relaxed);
      last_sample_ns_.store(s.time, std::memory_order_relaxed);
      if (!battery_.try_push(s)) counters_.samples_dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    case kRangeMeasurementId: {
      const auto d = decode_range_measurement(t.bytes());
      if (!d.ok()) return count_reject(RejectReason::bad_payload);
      const RangeMeasurement& m = *d;
      msg::RangeSample s;
      s.time = t.timestamp;
      s.source_node = t.source_node;
      s.sensor_id = m.sensor_id;
      s.range = m.range;
      s.validity = static_cast<msg::RangeValidity>(m.reading_type);
      // A "valid" reading that is not a finite, non-negative number is not valid.
      if (s.validity == msg::RangeValidity::valid && !(m.range >= 0.0f && m.range < 65504.0f)) {
        s.validity = msg::RangeValidity::undefined;
      }
      s.field_of_view = m.field_of_view;
      s.sensor_type = static_cast<std::uint8_t>(m.sensor_type);
      s.sensor_timestamp_us = m.timestamp_us;
      counters_.range_samples.fetch_add(1, std::memory_order_relaxed);
      last_sample_ns_.store(s.time, std::memory_order_relaxed);
      if (!range_.try_push(s)) counters_.samples_dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    default:
      return;
  }
}

void DronecanNode::handle(const hal::CanFrame& frame_in) {
  counters_.frames_received.fetch_add(1, std::memory_order_relaxed);
  hal::CanFrame frame = frame_in;
  if (frame.timestamp == 0) frame.timestamp = clock_.now();
  Transfer t;
  RejectReason why{};
  const auto outcome = reassembler_.accept(frame, t, why);
  // The reassembler also counts reasons it finds on the way (timeouts,
  // interrupted transfers): mirror all of its counters.
  for (std::size_t r = 0; r < kRejectReasonCount; ++r) {
    const std::uint64_t now_count = reassembler_.rejected(static_cast<RejectReason>(r));
    if (now_count != reassembler_seen_[r]) {
      counters_.rejected[r].fetch_add(now_count - reassembler_seen_[r], std::memory_order_relaxed);
      reassembler_seen_[r] = now_count;
    }
  }
  if (outcome == TransferReassembler::Outcome::complete) handle_transfer(t);
}

void DronecanNode::step(hal::TimeNs wait) {
  hal::TimeNs now = clock_.now();
  if (!bus_.is_open()) {
    if (now < next_open_) {
      clock_.sleep_until(now + wait < next_open_ ? now + wait : next_open_);
      check_offline(clock_.now());
      return;
    }
    if (!bus_.open(config_.interface_name)) {
      counters_.bus_errors.fetch_add(1, std::memory_order_relaxed);
      next_open_ = now + config_.reopen_period;
      return;
    }
    counters_.bus_opens.fetch_add(1, std::memory_order_relaxed);
    bus_up_.store(true, std::memory_order_relaxed);
    const hal::CanFilter filters[] = {
        {static_cast<std::uint32_t>(kNodeStatusId) << 8, 0xFFFF80u, true},
        {static_cast<std::uint32_t>(kBatteryInfoId) << 8, 0xFFFF80u, true},
        {static_cast<std::uint32_t>(kRangeMeasurementId) << 8, 0xFFFF80u, true},
    };
    (void)bus_.set_filters(filters);  // not checked, as before this interface answered in Status
  }
  if (now >= next_status_) {
    send_status(now);
    next_status_ += config_.status_period;
    if (next_status_ <= now) next_status_ = now + config_.status_period;  // resynchronise, no burst
    if (!bus_.is_open()) return;
  }
  const hal::TimeNs until_status = next_status_ - now;
  hal::CanFrame frame;
  hal::TimeNs timeout = wait < until_status ? wait : until_status;
  for (std::size_t i = 0; i < kMaxFramesPerStep; ++i) {
    const hal::kit::Result<bool> received = bus_.receive(frame, timeout);
    if (!received) {
      bus_failed();
      break;
    }
    if (!*received) break;  // nothing within the timeout
    handle(frame);
    timeout = 0;
  }
  check_offline(clock_.now());
  rate_.update(clock_.now(), counters_.battery_samples.load(std::memory_order_relaxed) +
                                 counters_.range_samples.load(std::memory_order_relaxed));
}

}  // namespace drivers::dronecan
