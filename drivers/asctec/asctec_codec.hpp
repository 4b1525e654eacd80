#pragma once
// The AscTec low-level processor's host serial protocol as a pure codec: poll
// requests, CTRL_INPUT commands and the emergency stop to bytes; the
// vehicle's frames (">*>" u16 length, u8 descriptor, payload, u16 CRC, "<#<")
// and acknowledgements (">a" x "a<") from bytes, one byte at a time; payloads
// to SI samples in the project's frames. No I/O, no heap, never throws. Bad
// bytes are an error of a kind (AsctecError), counted by kind: the codecs'
// idiom of hal/kit/result.hpp.
//
// The LL's axes are not ours. We follow the public CCNY asctec_mav_framework
// (its LLToSI* conversions, used on Pelicans) for telemetry:
//   roll = -angle_roll, pitch = +angle_nick, yaw = -heading;
//   rates (p, q, r) = (-roll, +nick, -yaw); acc = -(x, y, z)
//   (so a level vehicle at rest, acc_z = -1 g, reads +9.81 up).
// Commands are scaled by a CommandScale, which comes from the vehicle
// description (firmware/vehicles/*.yaml: units per rad, signs); whoever flies
// the real vehicle must confirm every sign on the bench (props off).
#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/asctec/attitude_command.hpp"
#include "hal/kit/result.hpp"
#include "hal/kit/resync_window.hpp"
#include "hal/msg/autopilot.hpp"

namespace drivers::asctec {

// The LL's CRC: reflected CRC-CCITT (hal/kit/crc16.hpp) from this seed.
inline constexpr std::uint16_t kCrcSeed = 0x00FF;
std::uint16_t asctec_crc(const std::uint8_t* data, std::size_t n, std::uint16_t seed = kCrcSeed) noexcept;

// Poll mask bits.
inline constexpr std::uint16_t kMaskLlStatus = 0x0001;
inline constexpr std::uint16_t kMaskImuRawData = 0x0002;
inline constexpr std::uint16_t kMaskImuCalcData = 0x0004;
inline constexpr std::uint16_t kMaskRcData = 0x0008;
inline constexpr std::uint16_t kMaskCtrlOut = 0x0010;
inline constexpr std::uint16_t kMaskGpsData = 0x0080;
// Packet descriptors.
inline constexpr std::uint8_t kDescImuRawData = 0x01;
inline constexpr std::uint8_t kDescLlStatus = 0x02;
inline constexpr std::uint8_t kDescImuCalcData = 0x03;
inline constexpr std::uint8_t kDescCtrlOut = 0x11;
inline constexpr std::uint8_t kDescRcData = 0x15;
// Payload sizes on the wire.
inline constexpr std::size_t kLlStatusSize = 16;
inline constexpr std::size_t kImuRawDataSize = 28;
inline constexpr std::size_t kImuCalcDataSize = 92;
inline constexpr std::size_t kRcDataSize = 33;
inline constexpr std::size_t kCtrlOutSize = 16;
inline constexpr std::size_t kCtrlInputSize = 12;
inline constexpr std::size_t kMaxPayload = 256;

// --- host -> vehicle -----------------------------------------------------------
// ">*>p" + u16 mask, both bytes (little-endian). Returns 6.
std::size_t encode_poll(std::uint16_t mask, std::uint8_t* out) noexcept;
// ">*>me". Returns 5.
std::size_t encode_emergency_stop(std::uint8_t* out) noexcept;

// CTRL_INPUT, the one definition of the command on the wire (the flight
// image sends it, the simulated ARM7 reads it). Wire range: sticks
// -kStickMax..kStickMax (0 neutral), thrust 0..kThrustMax (0..100 %).
inline constexpr int kStickMax = 2047;
inline constexpr int kThrustMax = 4095;
inline constexpr std::int16_t kCtrlPitch = 0x01;  // ctrl bits: the axis is commanded
inline constexpr std::int16_t kCtrlRoll = 0x02;
inline constexpr std::int16_t kCtrlYaw = 0x04;
inline constexpr std::int16_t kCtrlThrust = 0x08;
struct CtrlInput {  // device units
  std::int16_t pitch = 0;
  std::int16_t roll = 0;
  std::int16_t yaw = 0;     // yaw rate
  std::int16_t thrust = 0;
  std::int16_t ctrl = 0;    // kCtrl* bits
  std::int16_t checksum() const noexcept;  // pitch+roll+yaw+thrust+ctrl+0xAAAA, wrapping
};
// ">*>di" + the 12 bytes (with the checksum). Returns 17.
std::size_t encode_ctrl_input(const CtrlInput& c, std::uint8_t* out) noexcept;

// How device units map to a command in our frame: wire = sign * value *
// units. Set from the vehicle description (firmware/vehicle_description);
// all zero until then (every command neutral, no thrust).
struct CommandScale {
  double angle_units_per_rad = 0.0;       // roll and pitch stick units per radian
  double yaw_rate_units_per_rad_s = 0.0;  // yaw stick units per rad/s
  double thrust_units_at_full = 0.0;      // thrust units for thrust 1.0, at most kThrustMax
  double roll_sign = 0.0, pitch_sign = 0.0, yaw_rate_sign = 0.0;  // +1 or -1
};
// SI command in the project's frame to device units, rounded and clamped to the wire range.
CtrlInput to_ctrl_input(const AttitudeCommand& c, const CommandScale& scale) noexcept;
// Device units to the SI command they stand for: how the LL reads CTRL_INPUT
// (the simulated ARM7 decodes with it). Inverts to_ctrl_input to within one
// unit, inside the wire range.
AttitudeCommand from_ctrl_input(const CtrlInput& c, const CommandScale& scale) noexcept;

// --- vehicle -> host -----------------------------------------------------------
enum class AsctecError : std::uint8_t {
  none = 0,
  garbage,       // bytes outside any frame (counted per run of bytes)
  bad_length,     // length field larger than any packet
  bad_crc,
  bad_trailer,    // no "<#<" where the length puts it: a cut frame
  bad_ack,        // ">a" x not followed by "a<"
  count
};
inline constexpr std::size_t kAsctecErrorCount = static_cast<std::size_t>(AsctecError::count);
const char* to_string(AsctecError e) noexcept;

enum class AsctecEvent : std::uint8_t { none, frame, ack, error };

struct AsctecFrame {
  std::uint8_t descriptor = 0;
  std::uint16_t length = 0;
  std::array<std::uint8_t, kMaxPayload> payload{};
};

// The longest frame on the wire: ">*>" len(2) desc payload crc(2) "<#<".
inline constexpr std::size_t kMaxFrameBytes = 3 + 2 + 1 + kMaxPayload + 2 + 3;

// Frames and acks from a byte stream. A frame that turns out bad (cut short,
// impossible length, wrong CRC, missing trailer) may have taken the start of
// the next frame, or whole frames, as its payload: the decoder keeps the
// bytes of the frame in progress and, after a bad one, re-scans them from the
// byte after its start marker, so nothing that followed the bad frame is
// lost. The bad frame counts as one error; the rest of its bytes count as
// garbage bytes, not as another error.
//
// Because of that re-scan one byte can complete more than one event: after
// feed(), call next() until it returns kNone (bytes fed while events are
// still waiting are not lost, only decoded later).
class AsctecDecoder {
 public:
  // Takes one byte; returns the first event it completes, or kNone.
  AsctecEvent feed(std::uint8_t byte) noexcept;
  // The next event from bytes already fed, or kNone when there is none.
  AsctecEvent next() noexcept;
  // Bytes fed but not yet decoded (they came after the last event's bytes).
  std::size_t pending() const noexcept { return window_.pending(); }
  // Valid after kFrame until the next feed() or next().
  const AsctecFrame& frame() const noexcept { return frame_; }
  std::uint8_t ack() const noexcept { return ack_; }            // valid after kAck
  AsctecError last_error() const noexcept { return last_error_; }
  // The last error as the house Error ("asctec: <kind>"), made on demand.
  hal::kit::Error error() const noexcept { return hal::kit::codec_error(last_error_, "asctec"); }
  // Forgets the frame in progress and every byte not yet decoded.
  void reset() noexcept;

  std::uint64_t frames() const noexcept { return frames_; }
  std::uint64_t acks() const noexcept { return acks_; }
  std::uint64_t errors(AsctecError e) const noexcept { return errors_[static_cast<std::size_t>(e)]; }
  const std::array<std::uint64_t, kAsctecErrorCount>& error_counts() const noexcept { return errors_; }
  // Bytes that belonged to no frame or ack (garbage and the remains of bad frames).
  std::uint64_t garbage_bytes() const noexcept { return window_.garbage_bytes(); }

 private:
  enum class State : std::uint8_t {
    sync0, sync1, sync2, len0, len1, desc, payload, crc0, crc1, end0, end1, end2, ack_byte, ack_end0,
    ack_end1
  };
  AsctecEvent step(std::uint8_t byte) noexcept;
  AsctecEvent fail(AsctecError e) noexcept;  // the candidate is bad: count it, re-scan after its first byte
  AsctecEvent not_a_start() noexcept;        // its first byte starts nothing: garbage, re-scan after it
  AsctecEvent accept(AsctecEvent e) noexcept;  // a frame or ack: its bytes are used up

  // The candidate (the frame or ack in progress, from its first '>') and the
  // bytes fed but not yet decoded; two frames' room (hal/kit/resync_window.hpp).
  hal::kit::ResyncWindow<2 * kMaxFrameBytes> window_;
  State state_ = State::sync0;
  AsctecFrame frame_;
  std::uint16_t pos_ = 0;
  std::uint16_t crc_rx_ = 0;
  std::uint8_t ack_ = 0;
  AsctecError last_error_ = AsctecError::none;
  std::uint64_t frames_ = 0;
  std::uint64_t acks_ = 0;
  std::array<std::uint64_t, kAsctecErrorCount> errors_{};
};

// --- payloads to SI --------------------------------------------------------------
// Each returns false when the payload is shorter than the packet's fields
// (longer is accepted: trust the length field, read the known prefix).
bool parse_ll_status(const std::uint8_t* p, std::size_t n, hal::TimeNs t, msg::BatteryVoltageSample& battery,
                     msg::FlightStateSample& state) noexcept;
bool parse_imu_calcdata(const std::uint8_t* p, std::size_t n, hal::TimeNs t, msg::AttitudeSample& attitude, msg::ImuSample& imu,
                        msg::HeightSample& height) noexcept;
bool parse_imu_rawdata(const std::uint8_t* p, std::size_t n, hal::TimeNs t, msg::ImuRawSample& raw) noexcept;
bool parse_rc_data(const std::uint8_t* p, std::size_t n, hal::TimeNs t, std::uint16_t serial_switch_threshold,
                   msg::RcSample& rc) noexcept;
bool parse_ctrl_out(const std::uint8_t* p, std::size_t n, hal::TimeNs t, msg::ControlOutputSample& out) noexcept;

// Unit conversions (exposed for the emulator's tests).
inline constexpr double kDegToRad = 0.017453292519943295;
inline constexpr double kAngleUnitRad = 0.001 * kDegToRad;        // 1000 = 1 degree
inline constexpr double kAngVelUnitRad = 0.0154 * kDegToRad;      // per unit, rad/s
inline constexpr double kAccUnit = 9.80665 / 10000.0;             // 10000 = 1 g

}  // namespace drivers::asctec
