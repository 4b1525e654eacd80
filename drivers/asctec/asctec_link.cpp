#include "drivers/asctec/asctec_link.hpp"

namespace drivers::asctec {

const char* to_string(AsctecLinkState s) noexcept {
  switch (s) {
    case AsctecLinkState::kStopped: return "stopped";
    case AsctecLinkState::kOpening: return "opening";
    case AsctecLinkState::kAlive: return "alive";
    case AsctecLinkState::kDead: return "dead";
  }
  return "?";
}

const char* to_string(AsctecFault f) noexcept {
  switch (f) {
    case AsctecFault::kOpenFailed: return "open failed";
    case AsctecFault::kDisconnected: return "disconnected";
    case AsctecFault::kWriteFailed: return "write failed";
    case AsctecFault::kLinkDead: return "link dead";
    case AsctecFault::kBadPayload: return "bad payload";
    case AsctecFault::kUnknownPacket: return "unknown packet";
    case AsctecFault::kAckTimeout: return "ack timeout";
    case AsctecFault::kUnexpectedAck: return "unexpected ack";
    case AsctecFault::kSerialDisabled: return "serial switch off";
    case AsctecFault::kCommandsRefused: return "command while serial off";
    case AsctecFault::kCommandDropped: return "command dropped";
    case AsctecFault::kRingFull: return "ring full";
    case AsctecFault::kCount: break;
  }
  return "?";
}

namespace {
constexpr hal::TimeNs kSlice = 10 * hal::kNsPerMs;  // longest wait: bounds command latency and stop()
constexpr int kEstopRepeats = 3;
}  // namespace

AsctecLink::AsctecLink(hal::SerialPort& port, hal::Clock& clock, AsctecLinkConfig config, AsctecSinks sinks)
    : port_(port), clock_(clock), config_(std::move(config)), sinks_(sinks) {
  byte_time_ns_ = config_.baud > 0 ? 10 * hal::kNsPerS / static_cast<hal::TimeNs>(config_.baud) : 0;
}

AsctecLink::~AsctecLink() { stop(); }

void AsctecLink::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void AsctecLink::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

bool AsctecLink::send_command(const AttitudeCommand& c) noexcept {
  if (commands_.try_push(c)) return true;
  count(AsctecFault::kCommandDropped);
  return false;
}

AsctecLinkStatus AsctecLink::status() const noexcept {
  AsctecLinkStatus s;
  s.state = state_.load(std::memory_order_relaxed);
  s.serial_enabled = serial_enabled_.load(std::memory_order_relaxed);
  s.rc_seen = rc_seen_.load(std::memory_order_relaxed);
  s.polls = polls_.load(std::memory_order_relaxed);
  s.frames = frames_.load(std::memory_order_relaxed);
  s.commands_sent = commands_sent_.load(std::memory_order_relaxed);
  s.acks = acks_.load(std::memory_order_relaxed);
  s.emergency_stops = estops_sent_.load(std::memory_order_relaxed);
  s.connects = connects_.load(std::memory_order_relaxed);
  s.last_ack_byte = last_ack_byte_.load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < kAsctecFaultCount; ++i) s.faults[i] = faults_[i].load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < kAsctecErrorCount; ++i) {
    s.codec_errors[i] = codec_errors_[i].load(std::memory_order_relaxed);
  }
  return s;
}

void AsctecLink::sync_codec_counters() noexcept {
  for (std::size_t i = 0; i < kAsctecErrorCount; ++i) {
    codec_errors_[i].store(static_cast<std::uint32_t>(decoder_.error_counts()[i]), std::memory_order_relaxed);
  }
}

void AsctecLink::sleep_interruptibly(hal::TimeNs d) noexcept {
  const hal::TimeNs end = clock_.now() + d;
  for (hal::TimeNs now = clock_.now(); now < end && !stop_.load(std::memory_order_relaxed); now = clock_.now()) {
    clock_.sleep_until(end - now > kSlice ? now + kSlice : end);
  }
}

void AsctecLink::run() noexcept {
  while (!stop_.load(std::memory_order_relaxed)) {
    state_.store(AsctecLinkState::kOpening, std::memory_order_relaxed);
    if (!port_.open(config_.path.c_str(), config_.baud).ok()) {
      count(AsctecFault::kOpenFailed);
      sleep_interruptibly(config_.reopen_period);
      continue;
    }
    connects_.fetch_add(1, std::memory_order_relaxed);
    session();
    port_.close();
    sync_codec_counters();
    if (!stop_.load(std::memory_order_relaxed)) sleep_interruptibly(config_.reopen_period);
  }
  if (port_.is_open()) port_.close();
  state_.store(AsctecLinkState::kStopped, std::memory_order_relaxed);
}

bool AsctecLink::write(const std::uint8_t* data, std::size_t n) noexcept {
  const hal::SerialResult r = port_.write_all(data, n, 50 * hal::kNsPerMs);
  if (r.ok()) return true;
  count(r.error == hal::SerialError::kDisconnected ? AsctecFault::kDisconnected : AsctecFault::kWriteFailed);
  return false;
}

void AsctecLink::session() noexcept {
  decoder_.reset();
  const hal::TimeNs period = hal::period_from_hz(config_.poll_rate_hz);
  hal::TimeNs now = clock_.now();
  hal::TimeNs next_poll = now;
  hal::TimeNs last_frame = now;  // a grace period before the first answer
  hal::TimeNs ack_deadline = 0;
  bool ack_pending = false;
  int estop_left = 0;
  std::uint64_t poll_index = 0;
  std::array<std::uint8_t, 512> rx{};
  std::array<std::uint8_t, 32> tx{};

  while (!stop_.load(std::memory_order_relaxed)) {
    now = clock_.now();
    if (estop_.exchange(false, std::memory_order_acq_rel)) {
      estop_left = kEstopRepeats;
      next_poll = now;  // send it now
    }
    if (now >= next_poll) {
      if (estop_left > 0) {
        --estop_left;
        if (!write(tx.data(), encode_emergency_stop(tx.data()))) return;
        estops_sent_.fetch_add(1, std::memory_order_relaxed);
      }
      const bool slow = config_.slow_divider <= 1 || poll_index % static_cast<std::uint64_t>(config_.slow_divider) == 0;
      const std::uint16_t mask = static_cast<std::uint16_t>(config_.fast_mask | (slow ? config_.slow_mask : 0));
      ++poll_index;
      if (!write(tx.data(), encode_poll(mask, tx.data()))) return;
      polls_.fetch_add(1, std::memory_order_relaxed);
      next_poll += period;
      if (next_poll <= now) next_poll = now + period;  // fell behind: no burst
    }
    // Commands: the newest one goes out as soon as the previous is settled.
    if (!ack_pending) {
      AttitudeCommand c;
      bool have = false;
      while (commands_.try_pop(c)) have = true;
      if (have) {
        if (rc_seen_.load(std::memory_order_relaxed) && !serial_enabled_.load(std::memory_order_relaxed)) {
          count(AsctecFault::kCommandsRefused);  // sent anyway: the switch may be flipped any moment
        }
        if (!write(tx.data(), encode_ctrl_input(to_ctrl_input(c, config_.scale), tx.data()))) return;
        commands_sent_.fetch_add(1, std::memory_order_relaxed);
        ack_pending = true;
        ack_deadline = now + config_.ack_timeout;
      }
    }
    if (ack_pending && now > ack_deadline) {
      count(AsctecFault::kAckTimeout);
      ack_pending = false;
    }
    if (now - last_frame > config_.dead_after && state_.load(std::memory_order_relaxed) != AsctecLinkState::kDead) {
      state_.store(AsctecLinkState::kDead, std::memory_order_relaxed);
      count(AsctecFault::kLinkDead);
    }

    hal::TimeNs wait = next_poll - clock_.now();
    if (wait > kSlice) wait = kSlice;
    if (wait < 0) wait = 0;
    const hal::SerialResult r = port_.read(rx.data(), rx.size(), wait);
    if (!r.ok()) {
      if (r.error == hal::SerialError::kTimeout) continue;
      count(AsctecFault::kDisconnected);
      return;
    }
    const hal::TimeNs t_read = clock_.now();
    for (std::size_t i = 0; i < r.bytes; ++i) {
      // One byte can complete several events (after a bad frame the decoder
      // re-scans the bytes that frame had taken).
      for (AsctecEvent e = decoder_.feed(rx[i]); e != AsctecEvent::kNone; e = decoder_.next()) {
        if (e == AsctecEvent::kFrame) {
          // Measured when its first byte left the LL: back off the bytes
          // behind it (not yet decoded, and still in this read) and the
          // frame's own length on the wire.
          const AsctecFrame& f = decoder_.frame();
          const auto behind = static_cast<hal::TimeNs>(decoder_.pending() + (r.bytes - i - 1) + 11 + f.length);
          on_frame(f, t_read - behind * byte_time_ns_);
          last_frame = t_read;
          state_.store(AsctecLinkState::kAlive, std::memory_order_relaxed);
        } else if (e == AsctecEvent::kAck) {
          last_ack_byte_.store(decoder_.ack(), std::memory_order_relaxed);
          if (ack_pending) {
            ack_pending = false;
            acks_.fetch_add(1, std::memory_order_relaxed);
          } else {
            count(AsctecFault::kUnexpectedAck);
          }
        } else if (e == AsctecEvent::kError) {
          sync_codec_counters();
        }
      }
    }
  }
}

void AsctecLink::on_frame(const AsctecFrame& f, hal::TimeNs t) noexcept {
  frames_.fetch_add(1, std::memory_order_relaxed);
  const std::uint8_t* p = f.payload.data();
  const std::size_t n = f.length;
  switch (f.descriptor) {
    case kDescLlStatus: {
      msg::BatteryVoltageSample b;
      msg::FlightStateSample s;
      if (!parse_ll_status(p, n, t, b, s)) {
        count(AsctecFault::kBadPayload);
        return;
      }
      publish(sinks_.battery, b);
      publish(sinks_.flight_state, s);
      return;
    }
    case kDescImuCalcData: {
      msg::AttitudeSample a;
      msg::ImuSample i;
      msg::HeightSample h;
      if (!parse_imu_calcdata(p, n, t, a, i, h)) {
        count(AsctecFault::kBadPayload);
        return;
      }
      publish(sinks_.attitude, a);
      publish(sinks_.imu, i);
      publish(sinks_.height, h);
      return;
    }
    case kDescImuRawData: {
      msg::ImuRawSample raw;
      if (!parse_imu_rawdata(p, n, t, raw)) {
        count(AsctecFault::kBadPayload);
        return;
      }
      publish(sinks_.imu_raw, raw);
      return;
    }
    case kDescRcData: {
      msg::RcSample rc;
      if (!parse_rc_data(p, n, t, config_.serial_switch_threshold, rc)) {
        count(AsctecFault::kBadPayload);
        return;
      }
      const bool was = serial_enabled_.load(std::memory_order_relaxed);
      const bool seen = rc_seen_.load(std::memory_order_relaxed);
      if (!rc.serial_enabled && (was || !seen)) count(AsctecFault::kSerialDisabled);
      serial_enabled_.store(rc.serial_enabled, std::memory_order_relaxed);
      rc_seen_.store(true, std::memory_order_relaxed);
      publish(sinks_.rc, rc);
      return;
    }
    case kDescCtrlOut: {
      msg::ControlOutputSample c;
      if (!parse_ctrl_out(p, n, t, c)) {
        count(AsctecFault::kBadPayload);
        return;
      }
      publish(sinks_.ctrl_out, c);
      return;
    }
    default:
      count(AsctecFault::kUnknownPacket);
      return;
  }
}

}  // namespace drivers::asctec
