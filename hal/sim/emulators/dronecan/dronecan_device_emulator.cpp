#include "hal/sim/emulators/dronecan/dronecan_device_emulator.hpp"

#include <cmath>
#include <cstring>

namespace hal::sim::emulators::dronecan {

namespace {

constexpr std::uint16_t kNodeStatus = 341;
constexpr std::uint64_t kNodeStatusSig = 0x0F0868D0C1A7C6F1ull;

struct CrcTable {
  std::array<std::uint16_t, 256> t{};
  CrcTable() {
    for (unsigned i = 0; i < 256; ++i) {
      std::uint16_t c = static_cast<std::uint16_t>(i << 8);
      for (int b = 0; b < 8; ++b) c = static_cast<std::uint16_t>((c & 0x8000) ? (c << 1) ^ 0x1021 : c << 1);
      t[i] = c;
    }
  }
};

void put_le(std::uint8_t*& p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) *p++ = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_half(std::uint8_t*& p, float v) { put_le(p, half_from_float_frexp(v), 2); }

}  // namespace

std::uint16_t crc16_ccitt_false_table(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  static const CrcTable table;
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>((crc << 8) ^ table.t[((crc >> 8) ^ data[i]) & 0xFF]);
  }
  return crc;
}

std::uint16_t half_from_float_frexp(float v) {
  const std::uint16_t sign = std::signbit(v) ? 0x8000 : 0;
  if (std::isnan(v)) return 0x7E00;
  const double a = std::fabs(static_cast<double>(v));
  if (std::isinf(a)) return static_cast<std::uint16_t>(sign | 0x7C00);
  if (a == 0.0) return sign;
  int e = 0;
  const double m = std::frexp(a, &e);  // a = m * 2^e, m in [0.5, 1)
  int biased = e - 1 + 15;
  if (biased <= 0) {  // subnormal: units of 2^-24
    const auto s = static_cast<long>(std::nearbyint(a * 16777216.0));
    return static_cast<std::uint16_t>(sign | static_cast<std::uint16_t>(s));
  }
  auto mant = static_cast<long>(std::nearbyint((2.0 * m - 1.0) * 1024.0));
  if (mant == 1024) {
    mant = 0;
    ++biased;
  }
  if (biased >= 31) return static_cast<std::uint16_t>(sign | 0x7C00);
  return static_cast<std::uint16_t>(sign | (biased << 10) | mant);
}

DronecanDeviceEmulator::DronecanDeviceEmulator(CanBus& bus, Clock& clock, std::string interface_name,
                                               std::uint8_t node_id, std::uint16_t data_type_id,
                                               std::uint64_t signature, TimeNs message_period,
                                               std::uint8_t priority)
    : bus_(bus),
      clock_(clock),
      ifname_(std::move(interface_name)),
      node_id_(node_id),
      dtid_(data_type_id),
      signature_(signature),
      period_(message_period),
      priority_(priority) {}

void DronecanDeviceEmulator::inject(Fault f, int count) { pending_faults_[static_cast<std::size_t>(f)] += count; }

void DronecanDeviceEmulator::set_disconnected(bool on) {
  disconnected_ = on;
  if (on) bus_.close();
}

void DronecanDeviceEmulator::send_frame(const CanFrame& f) {
  const kit::Status sent = bus_.send(f, 0);
  if (sent) {
    ++counters_.frames;
  } else {
    ++counters_.send_errors;
    if (sent.error().code() == kit::Errc::unavailable) bus_.close();  // reopened by step() once the link is back
  }
}

void DronecanDeviceEmulator::send_transfer(std::uint16_t dtid, std::uint64_t sig, const std::uint8_t* p,
                                           std::size_t n, std::uint8_t& tid, bool faults) {
  auto take = [&](Fault f) {
    int& c = pending_faults_[static_cast<std::size_t>(f)];
    if (!faults || c == 0) return false;
    --c;
    ++counters_.faults_applied;
    return true;
  };
  const std::uint32_t id = (static_cast<std::uint32_t>(priority_) << 24) | (static_cast<std::uint32_t>(dtid) << 8) |
                           node_id_;
  const bool repeat = take(Fault::repeat_transfer_id);
  const std::uint8_t this_tid = repeat ? static_cast<std::uint8_t>((tid + 31) & 31) : tid;
  if (!repeat) tid = static_cast<std::uint8_t>((tid + 1) & 31);
  ++counters_.transfers;

  CanFrame f;
  f.id = id;
  f.extended = true;
  if (n <= 7) {
    std::memcpy(f.data.data(), p, n);
    f.data[n] = static_cast<std::uint8_t>(0xC0 | this_tid);
    f.len = static_cast<std::uint8_t>(n + 1);
    send_frame(f);
    return;
  }
  std::array<std::uint8_t, 8> sigb{};
  for (int i = 0; i < 8; ++i) sigb[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(sig >> (8 * i));
  std::uint16_t crc = crc16_ccitt_false_table(sigb.data(), 8, 0xFFFF);
  crc = crc16_ccitt_false_table(p, n, crc);
  if (take(Fault::corrupt_crc)) crc ^= 0x0100;
  std::array<std::uint8_t, 80> stream{};
  stream[0] = static_cast<std::uint8_t>(crc);
  stream[1] = static_cast<std::uint8_t>(crc >> 8);
  std::memcpy(stream.data() + 2, p, n);
  const std::size_t total = n + 2;
  const std::size_t frames = (total + 6) / 7;
  const bool bad_toggle = frames > 2 && take(Fault::wrong_toggle);
  const bool lose = frames > 2 && take(Fault::lose_frame);
  const bool late = take(Fault::late_frame);
  for (std::size_t i = 0; i < frames; ++i) {
    const std::size_t len = total - i * 7 < 7 ? total - i * 7 : 7;
    std::memcpy(f.data.data(), stream.data() + i * 7, len);
    bool toggle = (i % 2) == 1;
    if (bad_toggle && i == 1) toggle = !toggle;
    f.data[len] = static_cast<std::uint8_t>((i == 0 ? 0x80 : 0) | (i + 1 == frames ? 0x40 : 0) | (toggle ? 0x20 : 0) |
                                            this_tid);
    f.len = static_cast<std::uint8_t>(len + 1);
    if (lose && i == 1) continue;
    if (late && i + 1 == frames) {
      late_frame_ = f;
      has_late_ = true;
      late_due_ = clock_.now() + late_by_;
      continue;
    }
    send_frame(f);
  }
}

void DronecanDeviceEmulator::step() {
  const TimeNs now = clock_.now();
  if (!started_) {
    started_ = true;
    t0_ = now;
    next_status_ = now;
    next_message_ = now;
  }
  if (disconnected_) return;
  if (!bus_.is_open() && !bus_.open(ifname_)) return;
  if (stalled_) {
    // Silence; the schedule slides so that, when the stall ends, the device
    // speaks at once and then on its period (no burst of missed transfers).
    next_status_ = now;
    next_message_ = now;
    return;
  }
  if (has_late_ && now >= late_due_) {
    has_late_ = false;
    send_frame(late_frame_);
  }
  if (now >= next_status_) {
    std::array<std::uint8_t, 7> s{};
    std::uint8_t* p = s.data();
    put_le(p, static_cast<std::uint64_t>((now - t0_) / kNsPerS), 4);
    *p++ = static_cast<std::uint8_t>(health_ << 6);  // mode operational, sub-mode 0
    put_le(p, 0, 2);
    send_transfer(kNodeStatus, kNodeStatusSig, s.data(), s.size(), status_tid_, false);
    next_status_ += kNsPerS;
    if (next_status_ <= now) next_status_ = now + kNsPerS;
  }
  if (now >= next_message_) {
    std::array<std::uint8_t, 64> buf{};
    const std::size_t n = payload(now, buf.data());
    send_transfer(dtid_, signature_, buf.data(), n, message_tid_, true);
    next_message_ += period_;
    if (next_message_ <= now) next_message_ = now + period_;
  }
}

BatteryEmulator::BatteryEmulator(CanBus& bus, Clock& clock, std::string interface_name, std::uint8_t node_id,
                                 Source source, TimeNs period)
    : DronecanDeviceEmulator(bus, clock, std::move(interface_name), node_id, 1092, 0x249C26548A711966ull, period, 20),
      source_(std::move(source)) {}

std::size_t BatteryEmulator::payload(TimeNs now, std::uint8_t* out) {
  const BatteryState s = source_(now);
  std::uint8_t* p = out;
  put_half(p, s.temperature);
  put_half(p, s.voltage);
  put_half(p, s.current);
  put_half(p, s.voltage * s.current);  // average power over 10 s: the instantaneous one will do
  put_half(p, s.remaining_wh);
  put_half(p, s.full_wh);
  put_half(p, 0.0f);
  // u11 flags: the low byte, then its top 3 bits, then three u7, MSB first.
  *p++ = static_cast<std::uint8_t>(s.status_flags & 0xFF);
  const std::uint32_t bits = (static_cast<std::uint32_t>((s.status_flags >> 8) & 0x7) << 21) |
                             (static_cast<std::uint32_t>(s.state_of_health_pct & 0x7F) << 14) |
                             (static_cast<std::uint32_t>(s.state_of_charge_pct & 0x7F) << 7);  // stdev 0
  *p++ = static_cast<std::uint8_t>(bits >> 16);
  *p++ = static_cast<std::uint8_t>(bits >> 8);
  *p++ = static_cast<std::uint8_t>(bits);
  *p++ = s.battery_id;
  put_le(p, s.model_instance_id, 4);
  const std::size_t name = s.model_name.size() > 31 ? 31 : s.model_name.size();
  std::memcpy(p, s.model_name.data(), name);
  p += name;
  return static_cast<std::size_t>(p - out);
}

RangefinderEmulator::RangefinderEmulator(CanBus& bus, Clock& clock, std::string interface_name,
                                         std::uint8_t node_id, Source source, TimeNs period)
    : DronecanDeviceEmulator(bus, clock, std::move(interface_name), node_id, 1050, 0x68FFFE70FC771952ull, period, 16),
      source_(std::move(source)) {}

std::size_t RangefinderEmulator::payload(TimeNs now, std::uint8_t* out) {
  const RangeState s = source_(now);
  std::uint8_t* p = out;
  put_le(p, s.timestamp_us, 7);
  *p++ = s.sensor_id;
  // Orientation undefined: three int5 zeros and a false flag.
  *p++ = 0;
  *p++ = 0;
  put_half(p, s.field_of_view);
  *p++ = static_cast<std::uint8_t>(((s.sensor_type & 0x1F) << 3) | (s.reading_type & 0x7));
  put_half(p, s.range);
  return static_cast<std::size_t>(p - out);
}

}  // namespace hal::sim::emulators::dronecan
