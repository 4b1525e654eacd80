#include "drivers/dronecan/dronecan_codec.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace drivers::dronecan {

// --- CRC -------------------------------------------------------------------------
std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> bytes, std::uint16_t crc) noexcept {
  for (const std::uint8_t b : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(b) << 8));
    for (int i = 0; i < 8; ++i) {
      crc = (crc & 0x8000) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021) : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

std::uint16_t transfer_crc(std::uint64_t signature, std::span<const std::uint8_t> payload) noexcept {
  std::array<std::uint8_t, 8> sig{};
  for (std::size_t i = 0; i < 8; ++i) sig[i] = static_cast<std::uint8_t>(signature >> (8 * i));
  return crc16_ccitt_false(payload, crc16_ccitt_false(sig));
}

// --- half floats -----------------------------------------------------------------
std::uint16_t float16_from_float(float value) noexcept {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(value);
  const std::uint32_t sign = (x >> 16) & 0x8000u;
  const std::uint32_t exp = (x >> 23) & 0xFFu;
  std::uint32_t mant = x & 0x7FFFFFu;
  if (exp == 0xFF) return static_cast<std::uint16_t>(sign | 0x7C00u | (mant != 0 ? 0x200u : 0u));
  const int e = static_cast<int>(exp) - 127 + 15;
  if (e >= 31) return static_cast<std::uint16_t>(sign | 0x7C00u);
  if (e <= 0) {
    if (e < -10) return static_cast<std::uint16_t>(sign);  // below half the smallest subnormal
    mant |= 0x800000u;
    const int shift = 14 - e;  // 14..24
    std::uint32_t m = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1);
    const std::uint32_t half = 1u << (shift - 1);
    if (rem > half || (rem == half && (m & 1u) != 0)) ++m;
    return static_cast<std::uint16_t>(sign | m);
  }
  std::uint32_t h = (static_cast<std::uint32_t>(e) << 10) | (mant >> 13);
  const std::uint32_t rem = mant & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u) != 0)) ++h;  // a carry may reach infinity: correct
  return static_cast<std::uint16_t>(sign | h);
}

float float16_to_float(std::uint16_t half) noexcept {
  const std::uint32_t sign = (static_cast<std::uint32_t>(half) & 0x8000u) << 16;
  const std::uint32_t exp = (half >> 10) & 0x1Fu;
  const std::uint32_t mant = half & 0x3FFu;
  if (exp == 0) {
    const float v = std::ldexp(static_cast<float>(mant), -24);
    return sign != 0 ? -v : v;
  }
  if (exp == 31) return std::bit_cast<float>(sign | 0x7F800000u | (mant << 13));
  return std::bit_cast<float>(sign | ((exp - 15 + 127) << 23) | (mant << 13));
}

// --- bit stream ------------------------------------------------------------------
void BitWriter::put_bits(std::uint32_t value, int bits) noexcept {
  for (int i = bits - 1; i >= 0; --i) {
    const std::size_t byte = bit_ / 8;
    if (byte >= out_.size()) {
      overflow_ = true;
      return;
    }
    const int shift = 7 - static_cast<int>(bit_ % 8);
    const auto mask = static_cast<std::uint8_t>(1u << shift);
    if (((value >> i) & 1u) != 0) {
      out_[byte] = static_cast<std::uint8_t>(out_[byte] | mask);
    } else {
      out_[byte] = static_cast<std::uint8_t>(out_[byte] & ~mask);
    }
    ++bit_;
  }
}

void BitWriter::write_unsigned(std::uint64_t value, int bits) noexcept {
  const int whole = bits / 8;
  for (int i = 0; i < whole; ++i) put_bits(static_cast<std::uint32_t>((value >> (8 * i)) & 0xFF), 8);
  const int rest = bits % 8;
  if (rest != 0) put_bits(static_cast<std::uint32_t>((value >> (8 * whole)) & ((1u << rest) - 1)), rest);
}

void BitWriter::write_signed(std::int64_t value, int bits) noexcept {
  write_unsigned(static_cast<std::uint64_t>(value), bits);
}

std::uint32_t BitReader::get_bits(int bits) noexcept {
  std::uint32_t v = 0;
  for (int i = 0; i < bits; ++i) {
    const std::size_t byte = bit_ / 8;
    if (byte >= in_.size()) {
      underflow_ = true;
      return 0;
    }
    v = (v << 1) | ((in_[byte] >> (7 - bit_ % 8)) & 1u);
    ++bit_;
  }
  return v;
}

std::uint64_t BitReader::read_unsigned(int bits) noexcept {
  std::uint64_t v = 0;
  const int whole = bits / 8;
  for (int i = 0; i < whole; ++i) v |= static_cast<std::uint64_t>(get_bits(8)) << (8 * i);
  const int rest = bits % 8;
  if (rest != 0) v |= static_cast<std::uint64_t>(get_bits(rest)) << (8 * whole);
  return v;
}

std::int64_t BitReader::read_signed(int bits) noexcept {
  const std::uint64_t v = read_unsigned(bits);
  if (bits < 64 && ((v >> (bits - 1)) & 1u) != 0) {
    return static_cast<std::int64_t>(v | (~std::uint64_t{0} << bits));
  }
  return static_cast<std::int64_t>(v);
}

// --- messages ----------------------------------------------------------------------
std::size_t encode(const NodeStatus& m, std::span<std::uint8_t> out) noexcept {
  if (out.size() < NodeStatus::kSize) return 0;
  BitWriter w(out);
  w.write_unsigned(m.uptime_sec, 32);
  w.write_unsigned(static_cast<std::uint8_t>(m.health), 2);
  w.write_unsigned(static_cast<std::uint8_t>(m.mode), 3);
  w.write_unsigned(m.sub_mode, 3);
  w.write_unsigned(m.vendor_specific_status_code, 16);
  return w.byte_count();
}

const char* to_string(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::none: return "none";
    case DecodeError::too_short: return "too short";
    case DecodeError::too_long: return "too long";
    case DecodeError::bad_value: return "bad value";
    case DecodeError::count: break;
  }
  return "?";
}

hal::kit::Result<NodeStatus> decode_node_status(std::span<const std::uint8_t> payload) noexcept {
  constexpr std::string_view kWhere = "dronecan NodeStatus";
  if (payload.size() < NodeStatus::kSize) return hal::kit::codec_error(DecodeError::too_short, kWhere);
  if (payload.size() > NodeStatus::kSize) return hal::kit::codec_error(DecodeError::too_long, kWhere);
  BitReader rd(payload);
  NodeStatus m;
  m.uptime_sec = static_cast<std::uint32_t>(rd.read_unsigned(32));
  m.health = static_cast<Health>(rd.read_unsigned(2));
  m.mode = static_cast<Mode>(rd.read_unsigned(3));
  m.sub_mode = static_cast<std::uint8_t>(rd.read_unsigned(3));
  m.vendor_specific_status_code = static_cast<std::uint16_t>(rd.read_unsigned(16));
  const auto mode = static_cast<std::uint8_t>(m.mode);
  if (mode > 3 && mode != 7) return hal::kit::codec_error(DecodeError::bad_value, kWhere);  // 4..6 are reserved
  return m;
}

std::size_t encode(const RangeMeasurement& m, std::span<std::uint8_t> out) noexcept {
  if (out.size() < RangeMeasurement::kSize) return 0;
  BitWriter w(out);
  w.write_unsigned(m.timestamp_us, 56);
  w.write_unsigned(m.sensor_id, 8);
  for (const std::int8_t a : m.orientation) w.write_signed(a, 5);
  w.write_bool(m.orientation_defined);
  w.write_float16(m.field_of_view);
  w.write_unsigned(static_cast<std::uint8_t>(m.sensor_type), 5);
  w.write_unsigned(static_cast<std::uint8_t>(m.reading_type), 3);
  w.write_float16(m.range);
  return w.byte_count();
}

hal::kit::Result<RangeMeasurement> decode_range_measurement(std::span<const std::uint8_t> payload) noexcept {
  constexpr std::string_view kWhere = "dronecan RangeMeasurement";
  if (payload.size() < RangeMeasurement::kSize) return hal::kit::codec_error(DecodeError::too_short, kWhere);
  if (payload.size() > RangeMeasurement::kSize) return hal::kit::codec_error(DecodeError::too_long, kWhere);
  BitReader rd(payload);
  RangeMeasurement m;
  m.timestamp_us = rd.read_unsigned(56);
  m.sensor_id = static_cast<std::uint8_t>(rd.read_unsigned(8));
  for (std::int8_t& a : m.orientation) a = static_cast<std::int8_t>(rd.read_signed(5));
  m.orientation_defined = rd.read_bool();
  m.field_of_view = rd.read_float16();
  m.sensor_type = static_cast<RangeSensorType>(rd.read_unsigned(5));
  m.reading_type = static_cast<RangeReadingType>(rd.read_unsigned(3));
  m.range = rd.read_float16();
  return m;
}

std::size_t encode(const BatteryInfo& m, std::span<std::uint8_t> out) noexcept {
  const std::size_t name_len = m.model_name_length > BatteryInfo::kMaxNameLength ? BatteryInfo::kMaxNameLength
                                                                                  : m.model_name_length;
  if (out.size() < BatteryInfo::kFixedSize + name_len) return 0;
  BitWriter w(out);
  for (const float f : {m.temperature, m.voltage, m.current, m.average_power_10sec, m.remaining_capacity_wh,
                        m.full_charge_capacity_wh, m.hours_to_full_charge}) {
    w.write_float16(f);
  }
  w.write_unsigned(m.status_flags, 11);
  w.write_unsigned(m.state_of_health_pct, 7);
  w.write_unsigned(m.state_of_charge_pct, 7);
  w.write_unsigned(m.state_of_charge_pct_stdev, 7);
  w.write_unsigned(m.battery_id, 8);
  w.write_unsigned(m.model_instance_id, 32);
  // The last field, a byte array: no length prefix (tail array optimisation).
  for (std::size_t i = 0; i < name_len; ++i) w.write_unsigned(static_cast<std::uint8_t>(m.model_name[i]), 8);
  return w.byte_count();
}

hal::kit::Result<BatteryInfo> decode_battery_info(std::span<const std::uint8_t> payload) noexcept {
  constexpr std::string_view kWhere = "dronecan BatteryInfo";
  if (payload.size() < BatteryInfo::kFixedSize) return hal::kit::codec_error(DecodeError::too_short, kWhere);
  if (payload.size() > BatteryInfo::kMaxSize) return hal::kit::codec_error(DecodeError::too_long, kWhere);
  BitReader rd(payload);
  BatteryInfo m;
  for (float* f : {&m.temperature, &m.voltage, &m.current, &m.average_power_10sec, &m.remaining_capacity_wh,
                   &m.full_charge_capacity_wh, &m.hours_to_full_charge}) {
    *f = rd.read_float16();
  }
  m.status_flags = static_cast<std::uint16_t>(rd.read_unsigned(11));
  m.state_of_health_pct = static_cast<std::uint8_t>(rd.read_unsigned(7));
  m.state_of_charge_pct = static_cast<std::uint8_t>(rd.read_unsigned(7));
  m.state_of_charge_pct_stdev = static_cast<std::uint8_t>(rd.read_unsigned(7));
  m.battery_id = static_cast<std::uint8_t>(rd.read_unsigned(8));
  m.model_instance_id = static_cast<std::uint32_t>(rd.read_unsigned(32));
  m.model_name_length = static_cast<std::uint8_t>(payload.size() - BatteryInfo::kFixedSize);
  for (std::size_t i = 0; i < m.model_name_length; ++i) m.model_name[i] = static_cast<char>(rd.read_unsigned(8));
  return m;
}

// --- transfers --------------------------------------------------------------------
std::size_t split_transfer(const TransferHeader& h, std::span<const std::uint8_t> payload,
                           std::span<hal::CanFrame> out) noexcept {
  if (payload.size() > kMaxTransferPayload) return 0;
  const std::uint32_t id = message_can_id(h.priority, h.data_type_id, h.source_node);
  if (payload.size() <= 7) {
    if (out.empty()) return 0;
    hal::CanFrame& f = out[0];
    f = hal::CanFrame{};
    f.id = id;
    if (!payload.empty()) std::memcpy(f.data.data(), payload.data(), payload.size());
    f.data[payload.size()] = encode_tail({true, true, false, h.transfer_id});
    f.len = static_cast<std::uint8_t>(payload.size() + 1);
    return 1;
  }
  std::array<std::uint8_t, kMaxTransferPayload + 2> stream{};
  const std::uint16_t crc = transfer_crc(h.signature, payload);
  stream[0] = static_cast<std::uint8_t>(crc & 0xFF);
  stream[1] = static_cast<std::uint8_t>(crc >> 8);
  std::memcpy(stream.data() + 2, payload.data(), payload.size());
  const std::size_t total = payload.size() + 2;
  const std::size_t frames = (total + 6) / 7;
  if (out.size() < frames) return 0;
  bool toggle = false;
  for (std::size_t i = 0; i < frames; ++i) {
    hal::CanFrame& f = out[i];
    f = hal::CanFrame{};
    f.id = id;
    const std::size_t offset = i * 7;
    const std::size_t n = total - offset < 7 ? total - offset : 7;
    std::memcpy(f.data.data(), stream.data() + offset, n);
    f.data[n] = encode_tail({i == 0, i + 1 == frames, toggle, h.transfer_id});
    f.len = static_cast<std::uint8_t>(n + 1);
    toggle = !toggle;
  }
  return frames;
}

std::string_view to_string(RejectReason r) noexcept {
  switch (r) {
    case RejectReason::not_extended: return "not_extended";
    case RejectReason::remote_frame: return "remote_frame";
    case RejectReason::empty_frame: return "empty_frame";
    case RejectReason::service_frame: return "service_frame";
    case RejectReason::anonymous_frame: return "anonymous_frame";
    case RejectReason::missed_start: return "missed_start";
    case RejectReason::bad_toggle: return "bad_toggle";
    case RejectReason::unexpected_transfer_id: return "unexpected_transfer_id";
    case RejectReason::stale_transfer_id: return "stale_transfer_id";
    case RejectReason::bad_crc: return "bad_crc";
    case RejectReason::too_long: return "too_long";
    case RejectReason::transfer_timeout: return "transfer_timeout";
    case RejectReason::interrupted_transfer: return "interrupted_transfer";
    case RejectReason::no_session: return "no_session";
    case RejectReason::bad_payload: return "bad_payload";
    case RejectReason::count: break;
  }
  return "?";
}

TransferReassembler::TransferReassembler(std::span<const Subscription> subscriptions,
                                         hal::TimeNs transfer_timeout) noexcept
    : timeout_(transfer_timeout) {
  for (const Subscription& s : subscriptions) {
    if (type_count_ == kMaxTypes) break;
    types_[type_count_++] = s;
  }
}

std::uint64_t TransferReassembler::total_rejected() const noexcept {
  std::uint64_t n = 0;
  for (const std::uint64_t c : rejects_) n += c;
  return n;
}

TransferReassembler::Outcome TransferReassembler::reject(RejectReason r, RejectReason& why) noexcept {
  ++rejects_[static_cast<std::size_t>(r)];
  why = r;
  return Outcome::rejected;
}

TransferReassembler::Session* TransferReassembler::session_for(std::uint16_t dtid, std::uint8_t src,
                                                               hal::TimeNs now) noexcept {
  Session* free_slot = nullptr;
  Session* oldest = nullptr;
  for (Session& s : sessions_) {
    if (s.used && s.data_type_id == dtid && s.source_node == src) return &s;
    if (!s.used) {
      if (free_slot == nullptr) free_slot = &s;
    } else if (!s.active && (oldest == nullptr || s.last_frame < oldest->last_frame)) {
      oldest = &s;
    }
  }
  Session* s = free_slot;
  // Take over the least recently heard idle sender once its history is older
  // than a timeout (its transfer-id memory no longer matters).
  if (s == nullptr && oldest != nullptr && now - oldest->last_frame > timeout_) s = oldest;
  if (s == nullptr) return nullptr;
  *s = Session{};
  s->used = true;
  s->data_type_id = dtid;
  s->source_node = src;
  return s;
}

void TransferReassembler::finish(Session& s, Transfer& out, hal::TimeNs now) noexcept {
  out.priority = s.priority;
  out.data_type_id = s.data_type_id;
  out.source_node = s.source_node;
  out.transfer_id = s.transfer_id;
  out.timestamp = s.started;
  out.length = s.length;
  std::memcpy(out.payload.data(), s.payload.data(), s.length);
  s.active = false;
  s.has_completed = true;
  s.last_completed_id = s.transfer_id;
  s.last_completed = now;
  ++completed_;
}

TransferReassembler::Outcome TransferReassembler::accept(const hal::CanFrame& frame, Transfer& out,
                                                         RejectReason& why) noexcept {
  if (!frame.extended) return reject(RejectReason::not_extended, why);
  if (frame.remote) return reject(RejectReason::remote_frame, why);
  if (frame.len == 0 || frame.len > 8) return reject(RejectReason::empty_frame, why);
  const CanIdFields id = parse_can_id(frame.id);
  if (id.kind == FrameKind::service) return reject(RejectReason::service_frame, why);
  if (id.kind == FrameKind::anonymous_message) return reject(RejectReason::anonymous_frame, why);

  const Subscription* sub = nullptr;
  for (std::size_t i = 0; i < type_count_; ++i) {
    if (types_[i].data_type_id == id.data_type_id) sub = &types_[i];
  }
  if (sub == nullptr) {
    ++ignored_;
    return Outcome::ignored;
  }

  const hal::TimeNs now = frame.timestamp;
  const Tail tail = decode_tail(frame.data[frame.len - 1]);
  const std::span<const std::uint8_t> data(frame.data.data(), frame.len - 1u);
  Session* s = session_for(id.data_type_id, id.source_node, now);
  if (s == nullptr) return reject(RejectReason::no_session, why);

  if (s->active && now - s->last_frame > timeout_) {
    s->active = false;
    ++rejects_[static_cast<std::size_t>(RejectReason::transfer_timeout)];
  }

  if (tail.start_of_transfer) {
    if (tail.toggle) return reject(RejectReason::bad_toggle, why);
    if (s->has_completed && now - s->last_completed <= timeout_) {
      // A new transfer's id must be ahead of the last one (modulo 32, by less
      // than half the range); equal or behind is a repeat or a stale frame.
      const unsigned ahead = (tail.transfer_id - s->last_completed_id) & 0x1Fu;
      if (ahead == 0 || ahead >= 16) {
        s->last_frame = now;
        return reject(RejectReason::stale_transfer_id, why);
      }
    }
    if (s->active) {
      s->active = false;
      ++rejects_[static_cast<std::size_t>(RejectReason::interrupted_transfer)];
    }
    s->transfer_id = tail.transfer_id;
    s->priority = id.priority;
    s->started = now;
    s->last_frame = now;
    s->signature = sub->signature;
    if (tail.end_of_transfer) {
      s->length = static_cast<std::uint8_t>(data.size());
      std::memcpy(s->payload.data(), data.data(), data.size());
      finish(*s, out, now);
      return Outcome::complete;
    }
    if (data.size() < 2) return reject(RejectReason::empty_frame, why);
    s->crc = static_cast<std::uint16_t>(data[0] | (data[1] << 8));
    s->length = static_cast<std::uint8_t>(data.size() - 2);
    std::memcpy(s->payload.data(), data.data() + 2, data.size() - 2);
    s->active = true;
    s->next_toggle = true;
    return Outcome::incomplete;
  }

  if (!s->active) return reject(RejectReason::missed_start, why);
  if (tail.transfer_id != s->transfer_id) return reject(RejectReason::unexpected_transfer_id, why);
  // A repeated or out-of-order frame: dropped, the transfer goes on (the
  // right frame may still come).
  if (tail.toggle != s->next_toggle) return reject(RejectReason::bad_toggle, why);
  if (s->length + data.size() > kMaxTransferPayload) {
    s->active = false;
    return reject(RejectReason::too_long, why);
  }
  std::memcpy(s->payload.data() + s->length, data.data(), data.size());
  s->length = static_cast<std::uint8_t>(s->length + data.size());
  s->next_toggle = !s->next_toggle;
  s->last_frame = now;
  if (!tail.end_of_transfer) return Outcome::incomplete;
  if (transfer_crc(s->signature, {s->payload.data(), s->length}) != s->crc) {
    s->active = false;
    // The id is used up either way: a retransmission would be a new transfer.
    s->has_completed = true;
    s->last_completed_id = s->transfer_id;
    s->last_completed = now;
    return reject(RejectReason::bad_crc, why);
  }
  finish(*s, out, now);
  return Outcome::complete;
}

}  // namespace drivers::dronecan
