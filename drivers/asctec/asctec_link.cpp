#include "drivers/asctec/asctec_link.hpp"

namespace drivers::asctec {

const char* to_string(AsctecLinkState s) noexcept {
  switch (s) {
    case AsctecLinkState::stopped: return "stopped";
    case AsctecLinkState::opening: return "opening";
    case AsctecLinkState::alive: return "alive";
    case AsctecLinkState::dead: return "dead";
  }
  return "?";
}

const char* to_string(AsctecFault f) noexcept {
  switch (f) {
    case AsctecFault::open_failed: return "open failed";
    case AsctecFault::disconnected: return "disconnected";
    case AsctecFault::write_failed: return "write failed";
    case AsctecFault::link_dead: return "link dead";
    case AsctecFault::bad_payload: return "bad payload";
    case AsctecFault::unknown_packet: return "unknown packet";
    case AsctecFault::ack_timeout: return "ack timeout";
    case AsctecFault::unexpected_ack: return "unexpected ack";
    case AsctecFault::serial_disabled: return "serial switch off";
    case AsctecFault::commands_refused: return "command while serial off";
    case AsctecFault::command_dropped: return "command dropped";
    case AsctecFault::ring_full: return "ring full";
    case AsctecFault::count: break;
  }
  return "?";
}

namespace {
constexpr int kEstopRepeats = 3;
}  // namespace

AsctecLink::AsctecLink(hal::SerialPort& port, hal::Clock& clock, AsctecLinkConfig config, AsctecSinks sinks)
    : port_(port), clock_(clock), config_(std::move(config)), sinks_(sinks) {
  byte_time_ns_ = config_.baud > 0 ? 10 * hal::kNsPerS / static_cast<hal::TimeNs>(config_.baud) : 0;
  poll_period_ = hal::period_from_hz(config_.poll_rate_hz);
  command_period_ = config_.command_rate_hz > 0 ? hal::period_from_hz(config_.command_rate_hz) : 0;
  next_open_ = clock_.now();
}

AsctecLink::~AsctecLink() { stop(); }

void AsctecLink::stop() noexcept {
  thread_.stop();
  if (port_.is_open()) port_.close();
  sync_codec_counters();
  open_ = false;
  next_open_ = clock_.now();  // a later start() or step() opens at once
  state_.store(AsctecLinkState::stopped, std::memory_order_relaxed);
}

bool AsctecLink::send_command(const AttitudeCommand& c) noexcept {
  return send_ctrl_input(to_ctrl_input(c, config_.scale));
}

bool AsctecLink::send_ctrl_input(const CtrlInput& c) noexcept {
  if (commands_.try_push(c)) return true;
  count(AsctecFault::command_dropped);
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
  s.faults = faults_.snapshot();
  s.codec_errors = codec_errors_.snapshot();
  return s;
}

DriverStatus AsctecLink::driver_status() const noexcept {
  DriverStatus s;
  const AsctecLinkState st = state_.load(std::memory_order_relaxed);
  s.driver = "asctec";
  s.state = to_string(st);
  s.connected = st == AsctecLinkState::alive;
  s.connects = connects_.load(std::memory_order_relaxed);
  s.published = frames_.load(std::memory_order_relaxed);
  s.last_message_ns = last_frame_ns_.load(std::memory_order_relaxed);
  s.rate_hz = rate_.rate_hz();
  s.last_errno = last_errno_.load(std::memory_order_relaxed);
  faults_.fill(s.faults, s.fault_count, [](AsctecFault f) { return to_string(f); });
  codec_errors_.fill(s.codec_errors, s.codec_error_count, [](AsctecError e) { return to_string(e); });
  return s;
}

bool AsctecLink::write(const std::uint8_t* data, std::size_t n) noexcept {
  const hal::SerialResult r = port_.write_all(data, n, 50 * hal::kNsPerMs);
  if (r.ok()) return true;
  count(r.error == hal::SerialError::disconnected ? AsctecFault::disconnected : AsctecFault::write_failed);
  end_session();
  return false;
}

void AsctecLink::open_port(hal::TimeNs now) noexcept {
  state_.store(AsctecLinkState::opening, std::memory_order_relaxed);
  if (const hal::SerialResult r = port_.open(config_.path.c_str(), config_.baud); !r.ok()) {
    last_errno_.store(r.sys_errno, std::memory_order_relaxed);
    count(AsctecFault::open_failed);
    next_open_ = now + config_.reopen_period;
    return;
  }
  connects_.fetch_add(1, std::memory_order_relaxed);
  open_ = true;
  decoder_.reset();
  next_poll_ = now;
  last_frame_ = now;  // a grace period before the first answer
  ack_deadline_ = 0;
  ack_pending_ = false;
  estop_left_ = 0;
  poll_index_ = 0;
}

void AsctecLink::end_session() noexcept {
  port_.close();
  sync_codec_counters();
  open_ = false;
  next_open_ = clock_.now() + config_.reopen_period;
}

bool AsctecLink::send_due(hal::TimeNs now) noexcept {
  if (estop_.exchange(false, std::memory_order_acq_rel)) {
    estop_left_ = kEstopRepeats;
    next_poll_ = now;  // send it now
  }
  if (now >= next_poll_) {
    if (estop_left_ > 0) {
      --estop_left_;
      if (!write(tx_.data(), encode_emergency_stop(tx_.data()))) return false;
      estops_sent_.fetch_add(1, std::memory_order_relaxed);
    }
    const bool slow = config_.slow_divider <= 1 || poll_index_ % static_cast<std::uint64_t>(config_.slow_divider) == 0;
    const std::uint16_t mask = static_cast<std::uint16_t>(config_.fast_mask | (slow ? config_.slow_mask : 0));
    ++poll_index_;
    if (!write(tx_.data(), encode_poll(mask, tx_.data()))) return false;
    polls_.fetch_add(1, std::memory_order_relaxed);
    next_poll_ += poll_period_;
    if (next_poll_ <= now) next_poll_ = now + poll_period_;  // fell behind: no burst
  }
  // Commands: the newest one goes out as soon as the previous is settled.
  if (!ack_pending_ && now >= next_command_) {
    CtrlInput c;
    bool have = false;
    while (commands_.try_pop(c)) have = true;
    if (have) {
      if (rc_seen_.load(std::memory_order_relaxed) && !serial_enabled_.load(std::memory_order_relaxed)) {
        count(AsctecFault::commands_refused);  // sent anyway: the switch may be flipped any moment
      }
      if (!write(tx_.data(), encode_ctrl_input(c, tx_.data()))) return false;
      commands_sent_.fetch_add(1, std::memory_order_relaxed);
      next_command_ = now + command_period_;
      ack_pending_ = true;
      ack_deadline_ = now + config_.ack_timeout;
    }
  }
  if (ack_pending_ && now > ack_deadline_) {
    count(AsctecFault::ack_timeout);
    ack_pending_ = false;
  }
  if (now - last_frame_ > config_.dead_after && state_.load(std::memory_order_relaxed) != AsctecLinkState::dead) {
    state_.store(AsctecLinkState::dead, std::memory_order_relaxed);
    count(AsctecFault::link_dead);
  }
  return true;
}

void AsctecLink::step(hal::TimeNs wait) noexcept {
  const hal::TimeNs now = clock_.now();
  if (!open_) {
    if (now < next_open_) {
      if (wait > 0) clock_.sleep_until(next_open_ - now < wait ? next_open_ : now + wait);
      return;
    }
    open_port(now);
    if (!open_) return;
  }
  if (!send_due(now)) return;
  hal::TimeNs timeout = next_poll_ - clock_.now();
  if (timeout > wait) timeout = wait;
  if (timeout < 0) timeout = 0;
  const hal::SerialResult r = port_.read(rx_.data(), rx_.size(), timeout);
  if (!r.ok()) {
    if (r.error == hal::SerialError::timeout) return;
    count(AsctecFault::disconnected);
    end_session();
    return;
  }
  const hal::TimeNs t_read = clock_.now();
  receive(rx_.data(), r.bytes, t_read);
  rate_.update(t_read, frames_.load(std::memory_order_relaxed));
}

void AsctecLink::receive(const std::uint8_t* bytes, std::size_t n, hal::TimeNs t_read) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    // One byte can complete several events (after a bad frame the decoder
    // re-scans the bytes that frame had taken).
    for (AsctecEvent e = decoder_.feed(bytes[i]); e != AsctecEvent::none; e = decoder_.next()) {
      if (e == AsctecEvent::frame) {
        // Measured when its first byte left the LL: back off the bytes
        // behind it (not yet decoded, and still in this read) and the
        // frame's own length on the wire.
        const AsctecFrame& f = decoder_.frame();
        const auto behind = static_cast<hal::TimeNs>(decoder_.pending() + (n - i - 1) + 11 + f.length);
        const hal::TimeNs t = t_read - behind * byte_time_ns_;
        on_frame(f, t);
        last_frame_ = t_read;
        last_frame_ns_.store(t, std::memory_order_relaxed);
        state_.store(AsctecLinkState::alive, std::memory_order_relaxed);
      } else if (e == AsctecEvent::ack) {
        last_ack_byte_.store(decoder_.ack(), std::memory_order_relaxed);
        if (ack_pending_) {
          ack_pending_ = false;
          acks_.fetch_add(1, std::memory_order_relaxed);
        } else {
          count(AsctecFault::unexpected_ack);
        }
      } else if (e == AsctecEvent::error) {
        sync_codec_counters();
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
        count(AsctecFault::bad_payload);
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
        count(AsctecFault::bad_payload);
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
        count(AsctecFault::bad_payload);
        return;
      }
      publish(sinks_.imu_raw, raw);
      return;
    }
    case kDescRcData: {
      msg::RcSample rc;
      if (!parse_rc_data(p, n, t, config_.serial_switch_threshold, rc)) {
        count(AsctecFault::bad_payload);
        return;
      }
      const bool was = serial_enabled_.load(std::memory_order_relaxed);
      const bool seen = rc_seen_.load(std::memory_order_relaxed);
      if (!rc.serial_enabled && (was || !seen)) count(AsctecFault::serial_disabled);
      serial_enabled_.store(rc.serial_enabled, std::memory_order_relaxed);
      rc_seen_.store(true, std::memory_order_relaxed);
      publish(sinks_.rc, rc);
      return;
    }
    case kDescCtrlOut: {
      msg::ControlOutputSample c;
      if (!parse_ctrl_out(p, n, t, c)) {
        count(AsctecFault::bad_payload);
        return;
      }
      publish(sinks_.ctrl_out, c);
      return;
    }
    default:
      count(AsctecFault::unknown_packet);
      return;
  }
}

}  // namespace drivers::asctec
