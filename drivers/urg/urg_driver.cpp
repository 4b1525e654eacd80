#include "drivers/urg/urg_driver.hpp"

#include <charconv>
#include <cmath>
#include <limits>

namespace drivers::urg {

const char* to_string(UrgState s) noexcept {
  switch (s) {
    case UrgState::stopped: return "stopped";
    case UrgState::opening: return "opening";
    case UrgState::handshake: return "handshake";
    case UrgState::streaming: return "streaming";
    case UrgState::wrong_model: return "wrong model";
    case UrgState::laser_fault: return "laser fault";
  }
  return "?";
}

const char* to_string(UrgFault f) noexcept {
  switch (f) {
    case UrgFault::open_failed: return "open failed";
    case UrgFault::disconnected: return "disconnected";
    case UrgFault::write_failed: return "write failed";
    case UrgFault::reply_timeout: return "reply timeout";
    case UrgFault::scan_stall: return "scan stall";
    case UrgFault::unexpected_reply: return "unexpected reply";
    case UrgFault::command_refused: return "command refused";
    case UrgFault::wrong_model: return "wrong model";
    case UrgFault::laser_malfunction: return "laser malfunction";
    case UrgFault::device_stopped: return "device stopped";
    case UrgFault::hardware_error: return "hardware error";
    case UrgFault::bad_scan: return "bad scan";
    case UrgFault::clock_jump: return "clock jump";
    case UrgFault::ring_full: return "ring full";
    case UrgFault::count: break;
  }
  return "?";
}

namespace {
constexpr double kTwoPi = 6.283185307179586;

int parse_int(std::string_view s) noexcept {
  int v = -1;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return (r.ec == std::errc{} && r.ptr == s.data() + s.size()) ? v : -1;
}
}  // namespace

UrgDriver::UrgDriver(hal::SerialPort& port, hal::Clock& clock, UrgDriverConfig config,
                     hal::SpscRing<msg::LaserScan>& out)
    : port_(port), clock_(clock), config_(std::move(config)), out_(out) {
  md_len_ = scip_encode_md(false, config_.first_step, config_.last_step, 1, 0, 0, md_command_.data(),
                           md_command_.size());
  if (md_len_ > 0) --md_len_;  // keep the body only; send() adds the LF
  next_open_ = clock_.now();
}

UrgDriver::~UrgDriver() { stop(); }

void UrgDriver::stop() noexcept {
  thread_.stop();
  if (port_.is_open()) port_.close();
  sync_codec_counters();
  phase_ = Phase::closed;
  next_open_ = clock_.now();  // a later start() or step() opens at once
  state_.store(UrgState::stopped, std::memory_order_relaxed);
}

UrgStatus UrgDriver::status() const noexcept {
  UrgStatus s;
  s.state = state_.load(std::memory_order_relaxed);
  s.scans = scans_.load(std::memory_order_relaxed);
  s.connects = connects_.load(std::memory_order_relaxed);
  s.faults = faults_.snapshot();
  s.codec_errors = codec_errors_.snapshot();
  s.last_scan_ns = last_scan_ns_.load(std::memory_order_relaxed);
  s.clock_offset_ns = clock_offset_ns_.load(std::memory_order_relaxed);
  s.clock_drift_ppm = static_cast<double>(clock_drift_ppm_.load(std::memory_order_relaxed));
  return s;
}

DriverStatus UrgDriver::driver_status() const noexcept {
  DriverStatus s;
  const UrgState st = state_.load(std::memory_order_relaxed);
  s.driver = "urg";
  s.state = to_string(st);
  s.connected = st == UrgState::streaming;
  s.connects = connects_.load(std::memory_order_relaxed);
  s.published = scans_.load(std::memory_order_relaxed);
  s.last_message_ns = last_scan_ns_.load(std::memory_order_relaxed);
  s.rate_hz = rate_.rate_hz();
  s.last_errno = last_errno_.load(std::memory_order_relaxed);
  faults_.fill(s.faults, s.fault_count, [](UrgFault f) { return to_string(f); });
  codec_errors_.fill(s.codec_errors, s.codec_error_count, [](ScipError e) { return to_string(e); });
  return s;
}

std::string_view UrgDriver::body_of(Command c) const noexcept {
  switch (c) {
    case Command::qt: return "QT";
    case Command::scip2: return "SCIP2.0";
    case Command::vv: return "VV";
    case Command::pp: return "PP";
    case Command::ii: return "II";
    case Command::bm: return "BM";
    case Command::md: return {md_command_.data(), md_len_};
  }
  return {};
}

void UrgDriver::step(hal::TimeNs wait) noexcept {
  const hal::TimeNs now = clock_.now();
  if (phase_ == Phase::closed) {
    if (now < next_open_) {
      if (wait > 0) clock_.sleep_until(next_open_ - now < wait ? next_open_ : now + wait);
      return;
    }
    open_port(now);
    return;
  }
  const hal::TimeNs deadline =
      phase_ == Phase::streaming ? last_scan_ + config_.scan_timeout : command_deadline_;
  hal::TimeNs timeout = deadline - now < wait ? deadline - now : wait;
  if (timeout < 0) timeout = 0;
  const hal::SerialResult r = port_.read(rx_.data(), rx_.size(), timeout);
  if (r.ok()) {
    rx_time_ = clock_.now();
    for (std::size_t i = 0; i < r.bytes && phase_ != Phase::closed; ++i) {
      const ScipEvent e = decoder_.feed(rx_[i]);
      if (e == ScipEvent::reply) on_reply();
      if (e == ScipEvent::error) sync_codec_counters();
    }
  } else if (r.error != hal::SerialError::timeout) {
    count(UrgFault::disconnected);
    lost_ = true;
    end_session();
    return;
  }
  rate_.update(clock_.now(), scans_.load(std::memory_order_relaxed));
  if (phase_ == Phase::closed) return;
  const hal::TimeNs after = clock_.now();
  if (phase_ == Phase::streaming && after >= last_scan_ + config_.scan_timeout) {
    count(UrgFault::scan_stall);
    end_session();
  } else if (phase_ == Phase::command && after >= command_deadline_) {
    count(UrgFault::reply_timeout);
    // Quiet first is a courtesy: a device that does not answer QT may still talk SCIP2.0.
    if (command_ == Command::qt) {
      begin(Command::scip2);
    } else {
      end_session();
    }
  }
}

void UrgDriver::open_port(hal::TimeNs now) noexcept {
  state_.store(UrgState::opening, std::memory_order_relaxed);
  const hal::SerialResult r = port_.open(config_.path.c_str(), config_.baud);
  if (!r.ok()) {
    last_errno_.store(r.sys_errno, std::memory_order_relaxed);
    count(UrgFault::open_failed);
    next_open_ = now + config_.reopen_period;
    return;
  }
  decoder_.reset();
  lost_ = false;
  scan_clock_.reset();  // the sensor may have been power-cycled
  state_.store(UrgState::handshake, std::memory_order_relaxed);
  // Quiet first: a device left streaming answers QT after its scans.
  begin(Command::qt);
}

void UrgDriver::end_session() noexcept {
  if (port_.is_open() && !lost_) {
    // Leave the device quiet (it may still be streaming), then let go.
    send("QT");
  }
  port_.close();
  sync_codec_counters();
  phase_ = Phase::closed;
  const UrgState s = state_.load(std::memory_order_relaxed);
  const bool retry_slowly = s == UrgState::wrong_model || s == UrgState::laser_fault;
  next_open_ = clock_.now() + (retry_slowly ? config_.model_retry_period : config_.reopen_period);
}

bool UrgDriver::send(std::string_view body) noexcept {
  char buf[64];
  const std::size_t n = scip_encode_command(body, buf, sizeof buf);
  const hal::SerialResult r = port_.write_all(reinterpret_cast<const std::uint8_t*>(buf), n, config_.reply_timeout);
  if (!r.ok()) {
    const bool gone = r.error == hal::SerialError::disconnected;
    count(gone ? UrgFault::disconnected : UrgFault::write_failed);
    lost_ = lost_ || gone;
    return false;
  }
  return true;
}

void UrgDriver::begin(Command c) noexcept {
  const std::string_view body = body_of(c);
  command_ = c;
  phase_ = Phase::command;
  decoder_.expect_echo(body);
  if (!send(body)) {
    end_session();
    return;
  }
  command_deadline_ = clock_.now() + config_.reply_timeout;
}

bool UrgDriver::check_model(const ScipReply& pp) noexcept {
  const UrgModel& m = config_.model;
  const std::string_view model = pp.info("MODL");
  const bool ok = model.substr(0, m.model_prefix.size()) == m.model_prefix &&
                  parse_int(pp.info("DMIN")) == m.dmin_mm && parse_int(pp.info("DMAX")) == m.dmax_mm &&
                  parse_int(pp.info("ARES")) == m.ares && parse_int(pp.info("AMIN")) == m.amin &&
                  parse_int(pp.info("AMAX")) == m.amax && parse_int(pp.info("AFRT")) == m.afrt &&
                  parse_int(pp.info("SCAN")) == m.scan_rpm && config_.first_step >= m.amin &&
                  config_.last_step <= m.amax && config_.first_step <= config_.last_step;
  return ok;
}

void UrgDriver::on_reply() noexcept {
  const ScipReply& r = decoder_.reply();
  if (phase_ == Phase::streaming) {
    on_stream_reply(r);
  } else if (phase_ == Phase::command) {
    on_command_reply(r);
  }
}

bool UrgDriver::refused(bool ok) noexcept {
  if (ok) return false;
  count(UrgFault::command_refused);
  end_session();
  return true;
}

void UrgDriver::on_command_reply(const ScipReply& r) noexcept {
  if (r.echo_view() != body_of(command_)) {
    // A reply to another command (a scan of a device left streaming while we
    // wait for QT is expected, not counted).
    if (command_ != Command::qt) count(UrgFault::unexpected_reply);
    return;
  }
  const std::string_view st = r.status_view();
  switch (command_) {
    case Command::qt:
      begin(Command::scip2);
      return;
    case Command::scip2:
      if (refused(st == "0" || st == "00" || st == "0E")) return;
      begin(Command::vv);
      return;
    case Command::vv:
      if (refused(st == "00")) return;
      begin(Command::pp);
      return;
    case Command::pp:
      if (refused(st == "00")) return;
      if (!check_model(r)) {
        count(UrgFault::wrong_model);
        state_.store(UrgState::wrong_model, std::memory_order_relaxed);
        end_session();
        return;
      }
      begin(Command::ii);
      return;
    case Command::ii:
      if (refused(st == "00")) return;
      begin(Command::bm);
      return;
    case Command::bm: {
      const int n = r.status_number();
      if (n == 1) {
        count(UrgFault::laser_malfunction);
        state_.store(UrgState::laser_fault, std::memory_order_relaxed);
        end_session();
        return;
      }
      if (refused(n == 0 || n == 2)) return;
      begin(Command::md);
      return;
    }
    case Command::md:
      if (refused(st == "00")) return;
      connects_.fetch_add(1, std::memory_order_relaxed);
      phase_ = Phase::streaming;
      state_.store(UrgState::streaming, std::memory_order_relaxed);
      last_scan_ = clock_.now();
      return;
  }
}

void UrgDriver::on_stream_reply(const ScipReply& r) noexcept {
  if (r.echo_view() != body_of(Command::md)) {
    count(UrgFault::unexpected_reply);
    return;
  }
  const int st = r.status_number();
  if (st == 99) {
    last_scan_ = rx_time_;
    publish_scan(r, rx_time_);
  } else if (st == 0) {
    return;  // a repeated start acknowledgement
  } else if (st >= 21 && st <= 49) {
    count(UrgFault::device_stopped);
    end_session();
  } else if (st >= 50 && st <= 97) {
    count(UrgFault::hardware_error);
    end_session();
  } else {
    count(UrgFault::command_refused);
    end_session();
  }
}

void UrgDriver::publish_scan(const ScipReply& r, hal::TimeNs arrival) noexcept {
  const std::size_t expected = static_cast<std::size_t>(config_.last_step - config_.first_step + 1);
  const int n = scip_decode_values(r.data_view(), 3, values_.data(), values_.size());
  if (!r.has_timestamp || n < 0 || static_cast<std::size_t>(n) != expected) {
    count(UrgFault::bad_scan);
    return;
  }
  const std::uint64_t jumps_before = scan_clock_.jumps();
  const hal::TimeNs stamp = scan_clock_.map(r.timestamp_ms, arrival);
  if (scan_clock_.jumps() != jumps_before) count(UrgFault::clock_jump);

  const UrgModel& m = config_.model;
  msg::LaserScan& s = scratch_;
  s.stamp_ns = stamp;
  s.arrival_ns = arrival;
  s.sensor_time_ms = r.timestamp_ms;
  s.sequence = sequence_++;
  s.scan_period_ns = m.scan_rpm > 0 ? 60 * hal::kNsPerS / m.scan_rpm : 0;
  s.step_period_ns = m.ares > 0 ? s.scan_period_ns / m.ares : 0;
  s.first_step = config_.first_step;
  s.count = static_cast<std::uint16_t>(expected);
  const double step_angle = kTwoPi / static_cast<double>(m.ares);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < expected; ++i) {
    const int step = config_.first_step + static_cast<int>(i);
    const std::uint32_t v = values_[i];
    s.angle_rad[i] = static_cast<float>(static_cast<double>(step - m.afrt) * step_angle);
    s.raw[i] = static_cast<std::uint16_t>(v > 0xFFFFu ? 0xFFFFu : v);
    std::uint8_t f = 0;
    if (v >= static_cast<std::uint32_t>(m.dmin_mm) && v <= static_cast<std::uint32_t>(m.dmax_mm)) {
      f |= msg::kBeamValid;
      s.range_m[i] = static_cast<float>(v) * 0.001f;
    } else {
      s.range_m[i] = nan;
    }
    if (config_.mirror_a.contains(step)) f |= msg::kBeamMirrorA;
    if (config_.mirror_b.contains(step)) f |= msg::kBeamMirrorB;
    s.flags[i] = f;
  }
  if (out_.try_push(s)) {
    scans_.fetch_add(1, std::memory_order_relaxed);
  } else {
    count(UrgFault::ring_full);
  }
  last_scan_ns_.store(stamp, std::memory_order_relaxed);
  clock_offset_ns_.store(scan_clock_.offset_ns(), std::memory_order_relaxed);
  clock_drift_ppm_.store(static_cast<float>(scan_clock_.drift_ppm()), std::memory_order_relaxed);
}

}  // namespace drivers::urg
