#include "drivers/asctec/asctec_codec.hpp"

#include <cmath>
#include <cstring>

#include "hal/kit/angles.hpp"
#include "hal/kit/crc16.hpp"

namespace drivers::asctec {

std::uint16_t asctec_crc(const std::uint8_t* data, std::size_t n, std::uint16_t seed) noexcept {
  std::uint16_t crc = seed;
  for (std::size_t i = 0; i < n; ++i) crc = hal::kit::crc16_ccitt_reflected_update(crc, data[i]);
  return crc;
}

const char* to_string(AsctecError e) noexcept {
  switch (e) {
    case AsctecError::none: return "none";
    case AsctecError::garbage: return "garbage";
    case AsctecError::bad_length: return "bad length";
    case AsctecError::bad_crc: return "bad crc";
    case AsctecError::bad_trailer: return "bad trailer";
    case AsctecError::bad_ack: return "bad ack";
    case AsctecError::count: break;
  }
  return "?";
}

namespace {
void put_u16(std::uint8_t* out, std::uint16_t v) noexcept {
  out[0] = static_cast<std::uint8_t>(v & 0xFFu);
  out[1] = static_cast<std::uint8_t>(v >> 8);
}
void put_i16(std::uint8_t* out, std::int16_t v) noexcept { put_u16(out, static_cast<std::uint16_t>(v)); }
std::uint16_t u16(const std::uint8_t* p) noexcept { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::int16_t i16(const std::uint8_t* p) noexcept { return static_cast<std::int16_t>(u16(p)); }
std::uint32_t u32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::int32_t i32(const std::uint8_t* p) noexcept { return static_cast<std::int32_t>(u32(p)); }

std::int16_t clamp_round(double v, double lo, double hi) noexcept {
  if (!(v == v)) return 0;  // NaN commands nothing
  const double c = v < lo ? lo : (v > hi ? hi : v);
  return static_cast<std::int16_t>(std::lround(c));
}

}  // namespace

std::size_t encode_poll(std::uint16_t mask, std::uint8_t* out) noexcept {
  out[0] = '>';
  out[1] = '*';
  out[2] = '>';
  out[3] = 'p';
  put_u16(out + 4, mask);
  return 6;
}

std::size_t encode_emergency_stop(std::uint8_t* out) noexcept {
  out[0] = '>';
  out[1] = '*';
  out[2] = '>';
  out[3] = 'm';
  out[4] = 'e';
  return 5;
}

std::int16_t CtrlInput::checksum() const noexcept {
  const unsigned sum = static_cast<std::uint16_t>(pitch) + static_cast<std::uint16_t>(roll) +
                       static_cast<std::uint16_t>(yaw) + static_cast<std::uint16_t>(thrust) +
                       static_cast<std::uint16_t>(ctrl) + 0xAAAAu;
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(sum & 0xFFFFu));
}

std::size_t encode_ctrl_input(const CtrlInput& c, std::uint8_t* out) noexcept {
  out[0] = '>';
  out[1] = '*';
  out[2] = '>';
  out[3] = 'd';
  out[4] = 'i';
  put_i16(out + 5, c.pitch);
  put_i16(out + 7, c.roll);
  put_i16(out + 9, c.yaw);
  put_i16(out + 11, c.thrust);
  put_i16(out + 13, c.ctrl);
  put_i16(out + 15, c.checksum());
  return 17;
}

CtrlInput to_ctrl_input(const AttitudeCommand& c, const CommandScale& s) noexcept {
  CtrlInput out;
  out.pitch = clamp_round(s.pitch_sign * c.pitch_rad * s.angle_units_per_rad, -kStickMax, kStickMax);
  out.roll = clamp_round(s.roll_sign * c.roll_rad * s.angle_units_per_rad, -kStickMax, kStickMax);
  out.yaw = clamp_round(s.yaw_rate_sign * c.yaw_rate_rad_s * s.yaw_rate_units_per_rad_s, -kStickMax, kStickMax);
  out.thrust = clamp_round(c.thrust * s.thrust_units_at_full, 0, kThrustMax);
  out.ctrl = static_cast<std::int16_t>((c.enable_pitch ? kCtrlPitch : 0) | (c.enable_roll ? kCtrlRoll : 0) |
                                       (c.enable_yaw ? kCtrlYaw : 0) | (c.enable_thrust ? kCtrlThrust : 0));
  return out;
}

AttitudeCommand from_ctrl_input(const CtrlInput& c, const CommandScale& s) noexcept {
  AttitudeCommand out;
  out.pitch_rad = s.pitch_sign * c.pitch / s.angle_units_per_rad;
  out.roll_rad = s.roll_sign * c.roll / s.angle_units_per_rad;
  out.yaw_rate_rad_s = s.yaw_rate_sign * c.yaw / s.yaw_rate_units_per_rad_s;
  out.thrust = static_cast<double>(c.thrust) / s.thrust_units_at_full;
  out.enable_pitch = (c.ctrl & kCtrlPitch) != 0;
  out.enable_roll = (c.ctrl & kCtrlRoll) != 0;
  out.enable_yaw = (c.ctrl & kCtrlYaw) != 0;
  out.enable_thrust = (c.ctrl & kCtrlThrust) != 0;
  return out;
}

// --- decoder -------------------------------------------------------------------

void AsctecDecoder::reset() noexcept {
  window_.clear();
  state_ = State::sync0;
}

AsctecEvent AsctecDecoder::feed(std::uint8_t byte) noexcept {
  if (window_.push(byte)) state_ = State::sync0;  // unreachable: the window holds two frames
  return next();
}

AsctecEvent AsctecDecoder::next() noexcept {
  while (window_.unscanned()) {
    const AsctecEvent e = step(window_.take());
    if (e != AsctecEvent::none) return e;
  }
  return AsctecEvent::none;
}

AsctecEvent AsctecDecoder::fail(AsctecError e) noexcept {
  last_error_ = e;
  ++errors_[static_cast<std::size_t>(e)];
  // The bad frame's first byte is used up; everything after it is decoded
  // again, where the next frame may start.
  window_.reject();
  state_ = State::sync0;
  return AsctecEvent::error;
}

AsctecEvent AsctecDecoder::not_a_start() noexcept {
  // The candidate's first byte starts nothing: garbage. The bytes after it
  // are decoded again (a '>' among them may start a frame).
  state_ = State::sync0;
  if (!window_.skip()) return AsctecEvent::none;
  last_error_ = AsctecError::garbage;  // one error per run of garbage
  ++errors_[static_cast<std::size_t>(AsctecError::garbage)];
  return AsctecEvent::error;
}

AsctecEvent AsctecDecoder::accept(AsctecEvent e) noexcept {
  window_.accept();
  state_ = State::sync0;
  return e;
}

AsctecEvent AsctecDecoder::step(std::uint8_t b) noexcept {
  switch (state_) {
    case State::sync0:
      if (b != '>') return not_a_start();
      state_ = State::sync1;
      return AsctecEvent::none;
    case State::sync1:
      if (b == '*') {
        state_ = State::sync2;
        return AsctecEvent::none;
      }
      if (b == 'a') {
        state_ = State::ack_byte;
        return AsctecEvent::none;
      }
      return not_a_start();  // a lone '>'
    case State::sync2:
      if (b != '>') return not_a_start();
      state_ = State::len0;
      return AsctecEvent::none;
    case State::len0:
      frame_.length = b;
      state_ = State::len1;
      return AsctecEvent::none;
    case State::len1:
      frame_.length = static_cast<std::uint16_t>(frame_.length | (b << 8));
      if (frame_.length > kMaxPayload) return fail(AsctecError::bad_length);
      state_ = State::desc;
      return AsctecEvent::none;
    case State::desc:
      frame_.descriptor = b;
      pos_ = 0;
      state_ = frame_.length == 0 ? State::crc0 : State::payload;
      return AsctecEvent::none;
    case State::payload:
      frame_.payload[pos_++] = b;
      if (pos_ == frame_.length) state_ = State::crc0;
      return AsctecEvent::none;
    case State::crc0:
      crc_rx_ = b;
      state_ = State::crc1;
      return AsctecEvent::none;
    case State::crc1:
      crc_rx_ = static_cast<std::uint16_t>(crc_rx_ | (b << 8));
      state_ = State::end0;
      return AsctecEvent::none;
    case State::end0:
      if (b != '<') return fail(AsctecError::bad_trailer);
      state_ = State::end1;
      return AsctecEvent::none;
    case State::end1:
      if (b != '#') return fail(AsctecError::bad_trailer);
      state_ = State::end2;
      return AsctecEvent::none;
    case State::end2:
      if (b != '<') return fail(AsctecError::bad_trailer);
      if (asctec_crc(frame_.payload.data(), frame_.length) != crc_rx_) return fail(AsctecError::bad_crc);
      ++frames_;
      return accept(AsctecEvent::frame);
    case State::ack_byte:
      ack_ = b;
      state_ = State::ack_end0;
      return AsctecEvent::none;
    case State::ack_end0:
      if (b != 'a') return fail(AsctecError::bad_ack);
      state_ = State::ack_end1;
      return AsctecEvent::none;
    case State::ack_end1:
      if (b != '<') return fail(AsctecError::bad_ack);
      ++acks_;
      return accept(AsctecEvent::ack);
  }
  return AsctecEvent::none;
}

// --- payloads --------------------------------------------------------------------

bool parse_ll_status(const std::uint8_t* p, std::size_t n, hal::TimeNs t, msg::BatteryVoltageSample& battery,
                     msg::FlightStateSample& state) noexcept {
  if (n < kLlStatusSize) return false;
  battery.t_ns = t;
  battery.voltage_v = i16(p + 0) * 0.001;
  battery.voltage2_v = i16(p + 2) * 0.001;
  state.t_ns = t;
  state.status = i16(p + 4);
  state.cpu_cycles_per_s = i16(p + 6);  // the LL controller's main-loop cycles per second (about 1000)
  state.compass_enabled = p[8] != 0;
  state.command_checksum_errors = p[9];
  state.flying = p[10] != 0;
  state.motors_on = p[11] != 0;
  state.flight_mode = i16(p + 12);
  state.up_time_s = i16(p + 14);
  return true;
}

bool parse_imu_calcdata(const std::uint8_t* p, std::size_t n, hal::TimeNs t, msg::AttitudeSample& attitude, msg::ImuSample& imu,
                        msg::HeightSample& height) noexcept {
  if (n < kImuCalcDataSize) return false;
  const double nick = i32(p + 0) * kAngleUnitRad;
  const double roll = i32(p + 4) * kAngleUnitRad;
  const double heading = i32(p + 8) * kAngleUnitRad;
  attitude.t_ns = t;
  attitude.roll_rad = -roll;
  attitude.pitch_rad = nick;
  attitude.yaw_rad = hal::kit::wrap_angle(-heading);
  imu.t_ns = t;
  // angvel nick, roll, yaw at +12, +16, +20.
  imu.gyro_rad_s = {-(i32(p + 16) * kAngVelUnitRad), i32(p + 12) * kAngVelUnitRad, -(i32(p + 20) * kAngVelUnitRad)};
  // acc_x_calib, acc_y_calib, acc_z_calib at +24, +26, +28 (10000 = 1 g), all
  // three negated. The LL firmware fills only these; acc_x/y/z at +30..+34
  // (the "horizontal / vertical accelerations" of the SDK's struct) stay zero.
  imu.acc_m_s2 = {-(i16(p + 24) * kAccUnit), -(i16(p + 26) * kAccUnit), -(i16(p + 28) * kAccUnit)};
  height.t_ns = t;
  height.height_m = i32(p + 76) * 0.001;
  height.climb_rate_m_s = i32(p + 80) * 0.001;
  return true;
}

bool parse_imu_rawdata(const std::uint8_t* p, std::size_t n, hal::TimeNs t, msg::ImuRawSample& raw) noexcept {
  if (n < kImuRawDataSize) return false;
  raw.t_ns = t;
  raw.pressure = i32(p);
  for (std::size_t i = 0; i < 3; ++i) {
    raw.gyro[i] = i16(p + 4 + 2 * i);
    raw.mag[i] = i16(p + 10 + 2 * i);
    raw.acc[i] = i16(p + 16 + 2 * i);
  }
  raw.temp_gyro = u16(p + 22);
  raw.temp_adc = u32(p + 24);
  return true;
}

bool parse_rc_data(const std::uint8_t* p, std::size_t n, hal::TimeNs t, std::uint16_t serial_switch_threshold,
                   msg::RcSample& rc) noexcept {
  if (n < kRcDataSize) return false;
  rc.t_ns = t;
  for (std::size_t i = 0; i < 8; ++i) {
    rc.channels_in[i] = u16(p + 2 * i);
    rc.channels_out[i] = u16(p + 16 + 2 * i);
  }
  rc.lock = p[32];
  rc.serial_enabled = rc.channels_in[4] >= serial_switch_threshold;  // channel 5
  return true;
}

bool parse_ctrl_out(const std::uint8_t* p, std::size_t n, hal::TimeNs t, msg::ControlOutputSample& out) noexcept {
  if (n < kCtrlOutSize) return false;
  out.t_ns = t;
  out.nick = i32(p);
  out.roll = i32(p + 4);
  out.yaw = i32(p + 8);
  out.thrust = i32(p + 12);
  return true;
}

}  // namespace drivers::asctec
