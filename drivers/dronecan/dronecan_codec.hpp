#pragma once
// DroneCAN (UAVCAN v0) on classic CAN, as a pure codec: no I/O, no heap, no
// exceptions on bad bytes. Everything a node needs to talk to a battery
// monitor and a rangefinder:
// - the 29-bit id of a message frame (priority, data type id, source node);
// - the tail byte (start, end, toggle, transfer id);
// - CRC-16-CCITT-FALSE of a multi-frame transfer, seeded with the data type
//   signature (8 bytes, little-endian) and then over the payload;
// - the bit stream: fields packed most significant bit first; a field wider
//   than 8 bits is laid out as its little-endian bytes, the last partial byte
//   holding the field's top bits (the layout of libuavcan and pydronecan);
// - IEEE half floats;
// - three messages: uavcan.protocol.NodeStatus (341),
//   uavcan.equipment.range_sensor.Measurement (1050) and
//   uavcan.equipment.power.BatteryInfo (1092);
// - splitting a transfer into frames, and a reassembler that checks start,
//   toggle, transfer id, timeouts and the CRC, rejecting with a reason.
// Errors follow the codecs' idiom of hal/kit/result.hpp: a payload decodes to
// a Result whose error is the DecodeError kind ("dronecan NodeStatus: too
// short"); the reassembler answers each frame with an Outcome value and counts
// its rejections by RejectReason.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "hal/can_bus.hpp"
#include "hal/kit/result.hpp"
#include "hal/time.hpp"

namespace drivers::dronecan {

// --- data types --------------------------------------------------------------
inline constexpr std::uint16_t kNodeStatusId = 341;
inline constexpr std::uint64_t kNodeStatusSignature = 0x0F0868D0C1A7C6F1ull;
inline constexpr std::uint16_t kRangeMeasurementId = 1050;
inline constexpr std::uint64_t kRangeMeasurementSignature = 0x68FFFE70FC771952ull;
inline constexpr std::uint16_t kBatteryInfoId = 1092;
inline constexpr std::uint64_t kBatteryInfoSignature = 0x249C26548A711966ull;

// --- 29-bit id -----------------------------------------------------------------
inline constexpr std::uint8_t kMaxPriority = 31;
inline constexpr std::uint8_t kMaxNodeId = 127;

constexpr std::uint32_t message_can_id(std::uint8_t priority, std::uint16_t data_type_id,
                                       std::uint8_t source_node) noexcept {
  return (static_cast<std::uint32_t>(priority & 0x1F) << 24) | (static_cast<std::uint32_t>(data_type_id) << 8) |
         (source_node & 0x7Fu);
}

enum class FrameKind : std::uint8_t { message, anonymous_message, service };

struct CanIdFields {
  FrameKind kind = FrameKind::message;
  std::uint8_t priority = 0;
  std::uint16_t data_type_id = 0;  // messages: 16 bits; anonymous: 2 bits; services: 8 bits
  std::uint8_t source_node = 0;    // 0 for anonymous messages
};

constexpr CanIdFields parse_can_id(std::uint32_t id) noexcept {
  CanIdFields f;
  f.priority = static_cast<std::uint8_t>((id >> 24) & 0x1F);
  f.source_node = static_cast<std::uint8_t>(id & 0x7F);
  if ((id & 0x80u) != 0) {
    f.kind = FrameKind::service;
    f.data_type_id = static_cast<std::uint16_t>((id >> 16) & 0xFF);
  } else if (f.source_node == 0) {
    f.kind = FrameKind::anonymous_message;
    f.data_type_id = static_cast<std::uint16_t>((id >> 8) & 0x3);
  } else {
    f.data_type_id = static_cast<std::uint16_t>((id >> 8) & 0xFFFF);
  }
  return f;
}

// --- tail byte -----------------------------------------------------------------
struct Tail {
  bool start_of_transfer = true;
  bool end_of_transfer = true;
  bool toggle = false;
  std::uint8_t transfer_id = 0;  // 0..31
};

constexpr std::uint8_t encode_tail(const Tail& t) noexcept {
  return static_cast<std::uint8_t>((t.start_of_transfer ? 0x80 : 0) | (t.end_of_transfer ? 0x40 : 0) |
                                   (t.toggle ? 0x20 : 0) | (t.transfer_id & 0x1F));
}
constexpr Tail decode_tail(std::uint8_t b) noexcept {
  return Tail{(b & 0x80) != 0, (b & 0x40) != 0, (b & 0x20) != 0, static_cast<std::uint8_t>(b & 0x1F)};
}

// --- CRC -------------------------------------------------------------------------
// CRC-16-CCITT-FALSE: polynomial 0x1021, initial 0xFFFF, no reflection, no final XOR.
std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF) noexcept;
// The CRC of a multi-frame transfer: over the signature (little-endian) and then the payload.
std::uint16_t transfer_crc(std::uint64_t signature, std::span<const std::uint8_t> payload) noexcept;

// --- half floats -----------------------------------------------------------------
// Round to nearest even; overflow to infinity; NaN stays NaN.
std::uint16_t float16_from_float(float value) noexcept;
float float16_to_float(std::uint16_t half) noexcept;

// --- bit stream ------------------------------------------------------------------
class BitWriter {
 public:
  explicit BitWriter(std::span<std::uint8_t> out) noexcept : out_(out) {}
  void write_unsigned(std::uint64_t value, int bits) noexcept;  // 1..64 bits
  void write_signed(std::int64_t value, int bits) noexcept;     // two's complement, truncated
  void write_bool(bool v) noexcept { write_unsigned(v ? 1 : 0, 1); }
  void write_float16(float v) noexcept { write_unsigned(float16_from_float(v), 16); }
  std::size_t bit_count() const noexcept { return bit_; }
  std::size_t byte_count() const noexcept { return (bit_ + 7) / 8; }
  bool overflow() const noexcept { return overflow_; }

 private:
  void put_bits(std::uint32_t value, int bits) noexcept;  // MSB first, bits <= 8
  std::span<std::uint8_t> out_;
  std::size_t bit_ = 0;
  bool overflow_ = false;
};

class BitReader {
 public:
  explicit BitReader(std::span<const std::uint8_t> in) noexcept : in_(in) {}
  std::uint64_t read_unsigned(int bits) noexcept;
  std::int64_t read_signed(int bits) noexcept;  // sign-extended
  bool read_bool() noexcept { return read_unsigned(1) != 0; }
  float read_float16() noexcept { return float16_to_float(static_cast<std::uint16_t>(read_unsigned(16))); }
  std::size_t bits_left() const noexcept { return in_.size() * 8 > bit_ ? in_.size() * 8 - bit_ : 0; }
  std::size_t bit_position() const noexcept { return bit_; }
  bool underflow() const noexcept { return underflow_; }

 private:
  std::uint32_t get_bits(int bits) noexcept;
  std::span<const std::uint8_t> in_;
  std::size_t bit_ = 0;
  bool underflow_ = false;
};

// --- messages ----------------------------------------------------------------------
enum class Health : std::uint8_t { ok = 0, warning = 1, error = 2, critical = 3 };
enum class Mode : std::uint8_t { operational = 0, initialization = 1, maintenance = 2, software_update = 3, offline = 7 };

struct NodeStatus {
  static constexpr std::size_t kSize = 7;
  std::uint32_t uptime_sec = 0;
  Health health = Health::ok;
  Mode mode = Mode::operational;
  std::uint8_t sub_mode = 0;  // 3 bits
  std::uint16_t vendor_specific_status_code = 0;
};

enum class RangeSensorType : std::uint8_t { undefined = 0, sonar = 1, lidar = 2, radar = 3 };
enum class RangeReadingType : std::uint8_t { undefined = 0, valid_range = 1, too_close = 2, too_far = 3 };

struct RangeMeasurement {
  static constexpr std::size_t kSize = 15;
  std::uint64_t timestamp_us = 0;  // 56 bits, the sender's clock (0: unknown)
  std::uint8_t sensor_id = 0;
  // uavcan.CoarseOrientation: roll, pitch, yaw in units of pi/12, int5 each.
  std::array<std::int8_t, 3> orientation{};
  bool orientation_defined = false;
  float field_of_view = 0.0f;  // [rad]
  RangeSensorType sensor_type = RangeSensorType::undefined;  // 5 bits
  RangeReadingType reading_type = RangeReadingType::undefined;  // 3 bits
  float range = 0.0f;  // [m]
};

struct BatteryInfo {
  static constexpr std::size_t kFixedSize = 23;
  static constexpr std::size_t kMaxNameLength = 31;
  static constexpr std::size_t kMaxSize = kFixedSize + kMaxNameLength;
  float temperature = 0.0f;          // [K]
  float voltage = 0.0f;              // [V]
  float current = 0.0f;              // [A]
  float average_power_10sec = 0.0f;  // [W]
  float remaining_capacity_wh = 0.0f;
  float full_charge_capacity_wh = 0.0f;
  float hours_to_full_charge = 0.0f;
  std::uint16_t status_flags = 0;  // 11 bits
  std::uint8_t state_of_health_pct = 127;  // 7 bits, 127 unknown
  std::uint8_t state_of_charge_pct = 0;    // 7 bits
  std::uint8_t state_of_charge_pct_stdev = 0;
  std::uint8_t battery_id = 0;
  std::uint32_t model_instance_id = 0;
  std::uint8_t model_name_length = 0;
  std::array<char, kMaxNameLength> model_name{};

  std::string_view name() const noexcept { return {model_name.data(), model_name_length}; }
};

// Why a payload does not decode as its message.
enum class DecodeError : std::uint8_t { none = 0, too_short, too_long, bad_value, count };
const char* to_string(DecodeError e) noexcept;

// Encoders return the number of bytes written, 0 when out is too small.
std::size_t encode(const NodeStatus& m, std::span<std::uint8_t> out) noexcept;
std::size_t encode(const RangeMeasurement& m, std::span<std::uint8_t> out) noexcept;
std::size_t encode(const BatteryInfo& m, std::span<std::uint8_t> out) noexcept;
// Decoders: the message, or Errc::invalid_data with the DecodeError's text.
hal::kit::Result<NodeStatus> decode_node_status(std::span<const std::uint8_t> payload) noexcept;
hal::kit::Result<RangeMeasurement> decode_range_measurement(std::span<const std::uint8_t> payload) noexcept;
hal::kit::Result<BatteryInfo> decode_battery_info(std::span<const std::uint8_t> payload) noexcept;

// --- transfers --------------------------------------------------------------------
inline constexpr std::size_t kMaxTransferPayload = 64;
// A payload of kMaxTransferPayload bytes plus its CRC, 7 bytes a frame.
inline constexpr std::size_t kMaxTransferFrames = (kMaxTransferPayload + 2 + 6) / 7;

struct TransferHeader {
  std::uint8_t priority = 16;
  std::uint16_t data_type_id = 0;
  std::uint64_t signature = 0;
  std::uint8_t source_node = 0;
  std::uint8_t transfer_id = 0;
};

// Splits a message transfer into frames (single frame up to 7 bytes; else CRC
// first, 7 bytes a frame, toggling). Returns the frame count, 0 when the
// payload is longer than kMaxTransferPayload or out has too few frames.
std::size_t split_transfer(const TransferHeader& header, std::span<const std::uint8_t> payload,
                           std::span<hal::CanFrame> out) noexcept;

enum class RejectReason : std::uint8_t {
  not_extended = 0,     // an 11-bit frame on a DroneCAN bus
  remote_frame,
  empty_frame,          // no tail byte
  service_frame,        // requests/responses: this node serves none
  anonymous_frame,
  missed_start,         // a continuation frame with no transfer in progress
  bad_toggle,
  unexpected_transfer_id,
  stale_transfer_id,    // a new transfer whose id is not ahead of the last one
  bad_crc,
  too_long,             // more payload than kMaxTransferPayload
  transfer_timeout,     // a transfer abandoned half-way (its next frame came too late or never)
  interrupted_transfer, // a new start frame while a transfer was in progress
  no_session,           // more concurrent senders than the reassembler tracks
  bad_payload,          // a complete transfer that does not decode as its type
  count
};
inline constexpr std::size_t kRejectReasonCount = static_cast<std::size_t>(RejectReason::count);
std::string_view to_string(RejectReason r) noexcept;

struct Transfer {
  std::uint8_t priority = 0;
  std::uint16_t data_type_id = 0;
  std::uint8_t source_node = 0;
  std::uint8_t transfer_id = 0;
  hal::TimeNs timestamp = 0;  // receive time of the first frame
  std::uint8_t length = 0;
  std::array<std::uint8_t, kMaxTransferPayload> payload{};
  std::span<const std::uint8_t> bytes() const noexcept { return {payload.data(), length}; }
};

class TransferReassembler {
 public:
  static constexpr std::size_t kMaxTypes = 8;
  static constexpr std::size_t kMaxSessions = 16;
  static constexpr hal::TimeNs kDefaultTimeout = hal::kNsPerS;

  struct Subscription {
    std::uint16_t data_type_id;
    std::uint64_t signature;
  };
  enum class Outcome : std::uint8_t { incomplete, complete, rejected, ignored };

  // Types not subscribed are ignored (not rejected). At most kMaxTypes.
  explicit TransferReassembler(std::span<const Subscription> subscriptions,
                               hal::TimeNs transfer_timeout = kDefaultTimeout) noexcept;

  // Feeds one received frame (its timestamp is the time used for timeouts).
  // complete: out holds the transfer. rejected: why says why (also counted).
  Outcome accept(const hal::CanFrame& frame, Transfer& out, RejectReason& why) noexcept;

  std::uint64_t rejected(RejectReason r) const noexcept { return rejects_[static_cast<std::size_t>(r)]; }
  std::uint64_t total_rejected() const noexcept;
  std::uint64_t completed() const noexcept { return completed_; }
  std::uint64_t ignored() const noexcept { return ignored_; }

 private:
  struct Session {
    bool used = false;
    bool active = false;  // a multi-frame transfer in progress
    bool has_completed = false;
    std::uint16_t data_type_id = 0;
    std::uint8_t source_node = 0;
    std::uint8_t transfer_id = 0;
    std::uint8_t last_completed_id = 0;
    bool next_toggle = false;
    std::uint16_t crc = 0;
    std::uint64_t signature = 0;
    hal::TimeNs started = 0;
    hal::TimeNs last_frame = 0;
    hal::TimeNs last_completed = 0;
    std::uint8_t length = 0;
    std::uint8_t priority = 0;
    std::array<std::uint8_t, kMaxTransferPayload> payload{};
  };
  Outcome reject(RejectReason r, RejectReason& why) noexcept;
  Session* session_for(std::uint16_t dtid, std::uint8_t src, hal::TimeNs now) noexcept;
  void finish(Session& s, Transfer& out, hal::TimeNs now) noexcept;

  std::array<Subscription, kMaxTypes> types_{};
  std::size_t type_count_ = 0;
  hal::TimeNs timeout_;
  std::array<Session, kMaxSessions> sessions_{};
  std::array<std::uint64_t, kRejectReasonCount> rejects_{};
  std::uint64_t completed_ = 0;
  std::uint64_t ignored_ = 0;
};

}  // namespace drivers::dronecan
