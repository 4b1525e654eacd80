#include "drivers/urg/urg_driver.hpp"

#include <charconv>
#include <cmath>
#include <limits>

namespace drivers::urg {

const char* to_string(UrgState s) noexcept {
  switch (s) {
    case UrgState::kStopped: return "stopped";
    case UrgState::kOpening: return "opening";
    case UrgState::kHandshake: return "handshake";
    case UrgState::kStreaming: return "streaming";
    case UrgState::kWrongModel: return "wrong model";
    case UrgState::kLaserFault: return "laser fault";
  }
  return "?";
}

const char* to_string(UrgFault f) noexcept {
  switch (f) {
    case UrgFault::kOpenFailed: return "open failed";
    case UrgFault::kDisconnected: return "disconnected";
    case UrgFault::kWriteFailed: return "write failed";
    case UrgFault::kReplyTimeout: return "reply timeout";
    case UrgFault::kScanStall: return "scan stall";
    case UrgFault::kUnexpectedReply: return "unexpected reply";
    case UrgFault::kCommandRefused: return "command refused";
    case UrgFault::kWrongModel: return "wrong model";
    case UrgFault::kLaserMalfunction: return "laser malfunction";
    case UrgFault::kDeviceStopped: return "device stopped";
    case UrgFault::kHardwareError: return "hardware error";
    case UrgFault::kBadScan: return "bad scan";
    case UrgFault::kClockJump: return "clock jump";
    case UrgFault::kRingFull: return "ring full";
    case UrgFault::kCount: break;
  }
  return "?";
}

namespace {
constexpr hal::TimeNs kSlice = 20 * hal::kNsPerMs;  // longest uninterrupted wait: bounds stop() latency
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
}

UrgDriver::~UrgDriver() { stop(); }

void UrgDriver::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void UrgDriver::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

UrgStatus UrgDriver::status() const noexcept {
  UrgStatus s;
  s.state = state_.load(std::memory_order_relaxed);
  s.scans = scans_.load(std::memory_order_relaxed);
  s.connects = connects_.load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < kUrgFaultCount; ++i) s.faults[i] = faults_[i].load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < kScipErrorCount; ++i) {
    s.codec_errors[i] = codec_errors_[i].load(std::memory_order_relaxed);
  }
  s.last_scan_ns = last_scan_ns_.load(std::memory_order_relaxed);
  s.clock_offset_ns = clock_offset_ns_.load(std::memory_order_relaxed);
  s.clock_drift_ppm = static_cast<double>(clock_drift_ppm_.load(std::memory_order_relaxed));
  return s;
}

void UrgDriver::sync_codec_counters() noexcept {
  for (std::size_t i = 0; i < kScipErrorCount; ++i) {
    codec_errors_[i].store(static_cast<std::uint32_t>(decoder_.error_counts()[i]), std::memory_order_relaxed);
  }
}

void UrgDriver::sleep_interruptibly(hal::TimeNs duration) noexcept {
  const hal::TimeNs end = clock_.now() + duration;
  for (hal::TimeNs now = clock_.now(); now < end && !stop_.load(std::memory_order_relaxed); now = clock_.now()) {
    clock_.sleep_until(end - now > kSlice ? now + kSlice : end);
  }
}

void UrgDriver::run() noexcept {
  while (!stop_.load(std::memory_order_relaxed)) {
    state_.store(UrgState::kOpening, std::memory_order_relaxed);
    const hal::SerialResult r = port_.open(config_.path.c_str(), config_.baud);
    if (!r.ok()) {
      count(UrgFault::kOpenFailed);
      sleep_interruptibly(config_.reopen_period);
      continue;
    }
    decoder_.reset();
    lost_ = false;
    rx_pos_ = rx_len_ = 0;
    scan_clock_.reset();  // the sensor may have been power-cycled
    if (handshake()) {
      connects_.fetch_add(1, std::memory_order_relaxed);
      stream();
    }
    if (!stop_.load(std::memory_order_relaxed) && port_.is_open() && !lost_) {
      // Leave the device quiet (it may still be streaming), then let go.
      send("QT");
    }
    port_.close();
    sync_codec_counters();
    const UrgState s = state_.load(std::memory_order_relaxed);
    if (s == UrgState::kWrongModel || s == UrgState::kLaserFault) {
      sleep_interruptibly(config_.model_retry_period);
    } else {
      sleep_interruptibly(config_.reopen_period);
    }
  }
  if (port_.is_open()) port_.close();
  state_.store(UrgState::kStopped, std::memory_order_relaxed);
}

bool UrgDriver::send(std::string_view body) noexcept {
  char buf[64];
  const std::size_t n = scip_encode_command(body, buf, sizeof buf);
  const hal::SerialResult r = port_.write_all(reinterpret_cast<const std::uint8_t*>(buf), n, config_.reply_timeout);
  if (!r.ok()) {
    const bool gone = r.error == hal::SerialError::kDisconnected;
    count(gone ? UrgFault::kDisconnected : UrgFault::kWriteFailed);
    lost_ = lost_ || gone;
    return false;
  }
  return true;
}

UrgDriver::Wait UrgDriver::next_reply(hal::TimeNs deadline) noexcept {
  for (;;) {
    while (rx_pos_ < rx_len_) {
      const ScipEvent e = decoder_.feed(rx_[rx_pos_++]);
      if (e == ScipEvent::kReply) return Wait::kReply;
      if (e == ScipEvent::kError) sync_codec_counters();
    }
    if (stop_.load(std::memory_order_relaxed)) return Wait::kStop;
    const hal::TimeNs now = clock_.now();
    if (now >= deadline) return Wait::kTimeout;
    const hal::TimeNs wait = deadline - now < kSlice ? deadline - now : kSlice;
    const hal::SerialResult r = port_.read(rx_.data(), rx_.size(), wait);
    if (r.ok()) {
      rx_time_ = clock_.now();
      rx_pos_ = 0;
      rx_len_ = r.bytes;
      continue;
    }
    if (r.error == hal::SerialError::kTimeout) continue;
    count(UrgFault::kDisconnected);
    lost_ = true;
    return Wait::kLost;
  }
}

UrgDriver::Wait UrgDriver::transact(std::string_view body, bool count_others) noexcept {
  decoder_.expect_echo(body);
  if (!send(body)) return Wait::kLost;
  const hal::TimeNs deadline = clock_.now() + config_.reply_timeout;
  for (;;) {
    const Wait w = next_reply(deadline);
    if (w != Wait::kReply) {
      if (w == Wait::kTimeout) count(UrgFault::kReplyTimeout);
      return w;
    }
    if (decoder_.reply().echo_view() == body) return Wait::kReply;
    if (count_others) count(UrgFault::kUnexpectedReply);
  }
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

bool UrgDriver::handshake() noexcept {
  state_.store(UrgState::kHandshake, std::memory_order_relaxed);
  // Quiet first: a device left streaming answers QT after its scans.
  if (transact("QT", false) == Wait::kLost) return false;
  if (transact("SCIP2.0", true) != Wait::kReply) return false;
  {
    const std::string_view st = decoder_.reply().status_view();
    if (st != "0" && st != "00" && st != "0E") {
      count(UrgFault::kCommandRefused);
      return false;
    }
  }
  if (transact("VV", true) != Wait::kReply) return false;
  if (decoder_.reply().status_view() != "00") {
    count(UrgFault::kCommandRefused);
    return false;
  }
  if (transact("PP", true) != Wait::kReply) return false;
  if (decoder_.reply().status_view() != "00") {
    count(UrgFault::kCommandRefused);
    return false;
  }
  if (!check_model(decoder_.reply())) {
    count(UrgFault::kWrongModel);
    state_.store(UrgState::kWrongModel, std::memory_order_relaxed);
    return false;
  }
  if (transact("II", true) != Wait::kReply) return false;
  if (decoder_.reply().status_view() != "00") {
    count(UrgFault::kCommandRefused);
    return false;
  }
  if (transact("BM", true) != Wait::kReply) return false;
  {
    const int st = decoder_.reply().status_number();
    if (st == 1) {
      count(UrgFault::kLaserMalfunction);
      state_.store(UrgState::kLaserFault, std::memory_order_relaxed);
      return false;
    }
    if (st != 0 && st != 2) {
      count(UrgFault::kCommandRefused);
      return false;
    }
  }
  const std::string_view md(md_command_.data(), md_len_);
  if (transact(md, true) != Wait::kReply) return false;
  if (decoder_.reply().status_view() != "00") {
    count(UrgFault::kCommandRefused);
    return false;
  }
  return true;
}

void UrgDriver::stream() noexcept {
  state_.store(UrgState::kStreaming, std::memory_order_relaxed);
  const std::string_view md(md_command_.data(), md_len_);
  hal::TimeNs last_scan = clock_.now();
  for (;;) {
    const Wait w = next_reply(last_scan + config_.scan_timeout);
    if (w == Wait::kStop || w == Wait::kLost) return;
    if (w == Wait::kTimeout) {
      count(UrgFault::kScanStall);
      return;
    }
    const ScipReply& r = decoder_.reply();
    if (r.echo_view() != md) {
      count(UrgFault::kUnexpectedReply);
      continue;
    }
    const int st = r.status_number();
    if (st == 99) {
      last_scan = clock_.now();
      publish_scan(r, rx_time_);
    } else if (st == 0) {
      continue;  // a repeated start acknowledgement
    } else if (st >= 21 && st <= 49) {
      count(UrgFault::kDeviceStopped);
      return;
    } else if (st >= 50 && st <= 97) {
      count(UrgFault::kHardwareError);
      return;
    } else {
      count(UrgFault::kCommandRefused);
      return;
    }
  }
}

void UrgDriver::publish_scan(const ScipReply& r, hal::TimeNs arrival) noexcept {
  const std::size_t expected = static_cast<std::size_t>(config_.last_step - config_.first_step + 1);
  const int n = scip_decode_values(r.data_view(), 3, values_.data(), values_.size());
  if (!r.has_timestamp || n < 0 || static_cast<std::size_t>(n) != expected) {
    count(UrgFault::kBadScan);
    return;
  }
  const std::uint64_t jumps_before = scan_clock_.jumps();
  const hal::TimeNs stamp = scan_clock_.map(r.timestamp_ms, arrival);
  if (scan_clock_.jumps() != jumps_before) count(UrgFault::kClockJump);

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
    count(UrgFault::kRingFull);
  }
  last_scan_ns_.store(stamp, std::memory_order_relaxed);
  clock_offset_ns_.store(scan_clock_.offset_ns(), std::memory_order_relaxed);
  clock_drift_ppm_.store(static_cast<float>(scan_clock_.drift_ppm()), std::memory_order_relaxed);
}

}  // namespace drivers::urg
