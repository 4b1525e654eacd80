#include "hal/sim/emulators/asctec/asctec_emulator.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>

namespace hal::sim {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kRadToMilliDeg = 180000.0 / kPi;
constexpr double kG = 9.80665;

// The CRC as the AscTec SDK writes it (avr-libc's _crc_ccitt_update form).
std::uint16_t crc_update(std::uint16_t crc, std::uint8_t data) {
  data = static_cast<std::uint8_t>(data ^ (crc & 0xFF));
  data = static_cast<std::uint8_t>(data ^ (data << 4));
  return static_cast<std::uint16_t>(((static_cast<std::uint16_t>(data) << 8) | ((crc >> 8) & 0xFF)) ^
                                    static_cast<std::uint8_t>(data >> 4) ^ (static_cast<std::uint16_t>(data) << 3));
}

struct Writer {
  std::uint8_t* p;
  std::size_t n = 0;
  void i16(long v) {
    const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
    p[n++] = static_cast<std::uint8_t>(u);
    p[n++] = static_cast<std::uint8_t>(u >> 8);
  }
  void u16(unsigned v) { i16(static_cast<long>(static_cast<std::int16_t>(static_cast<std::uint16_t>(v)))); }
  void i32(long v) {
    const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
    for (int i = 0; i < 4; ++i) p[n++] = static_cast<std::uint8_t>(u >> (8 * i));
  }
  void u8(unsigned v) { p[n++] = static_cast<std::uint8_t>(v); }
};

long r(double v) { return std::lround(v); }

}  // namespace

AsctecEmulator::AsctecEmulator(std::string link_path, AsctecStateSource source)
    : SerialDeviceEmulator(std::move(link_path), Stall::drain), source_(std::move(source)) {}

AsctecEmulator::~AsctecEmulator() { stop(); }

void AsctecEmulator::power_up(TimeNs now) {
  cmd_len_ = 0;
  boot_ = now;
}

AsctecReceivedCommand AsctecEmulator::last_command() const {
  std::lock_guard<std::mutex> lock(command_mutex_);
  return last_command_;
}

void AsctecEmulator::serve(TimeNs wait) {
  std::uint8_t buf[256];
  const long n = line().read(buf, sizeof buf, wait);
  const TimeNs now = time_now();
  for (long i = 0; i < n; ++i) on_byte(buf[i], now);
}

void AsctecEmulator::on_byte(std::uint8_t b, TimeNs now) {
  static constexpr char kHead[] = ">*>";
  if (cmd_len_ < 3) {
    if (b == static_cast<std::uint8_t>(kHead[cmd_len_])) {
      cmd_[cmd_len_++] = b;
    } else {
      cmd_len_ = b == '>' ? 1 : 0;
      if (cmd_len_ == 1) cmd_[0] = b;
    }
    return;
  }
  cmd_[cmd_len_++] = b;
  const std::uint8_t kind = cmd_[3];
  if (kind == 'p') {
    if (cmd_len_ == 6) {
      answer_poll(static_cast<std::uint16_t>(cmd_[4] | (cmd_[5] << 8)), now);
      cmd_len_ = 0;
    }
  } else if (kind == 'd') {
    if (cmd_len_ == 5 && cmd_[4] != 'i') cmd_len_ = 0;
    if (cmd_len_ == 17) {
      on_ctrl_input(cmd_.data() + 5, now);
      cmd_len_ = 0;
    }
  } else if (kind == 'm') {
    if (cmd_len_ == 5) {
      if (cmd_[4] == 'e') {
        estops_.fetch_add(1);
        motors_on_.store(false);
      }
      cmd_len_ = 0;
    }
  } else {
    cmd_len_ = 0;
  }
}

void AsctecEmulator::on_ctrl_input(const std::uint8_t* p, TimeNs now) {
  auto get = [p](int i) { return static_cast<std::int16_t>(p[2 * i] | (p[2 * i + 1] << 8)); };
  AsctecReceivedCommand c{get(0), get(1), get(2), get(3), get(4)};
  const std::int16_t sum = get(5);
  const auto expect = static_cast<std::int16_t>(static_cast<std::uint16_t>(
      static_cast<std::uint16_t>(c.pitch) + static_cast<std::uint16_t>(c.roll) + static_cast<std::uint16_t>(c.yaw) +
      static_cast<std::uint16_t>(c.thrust) + static_cast<std::uint16_t>(c.ctrl) + 0xAAAAu));
  if (sum != expect) {
    rejected_.fetch_add(1);
    ++ll_checksum_errors_;
    return;
  }
  if (!serial_enabled_now_.load()) {
    ignored_.fetch_add(1);  // the pilot has not handed over: no ack
    return;
  }
  {
    std::lock_guard<std::mutex> lock(command_mutex_);
    last_command_ = c;
  }
  accepted_.fetch_add(1);
  if (sink_) sink_(c, now);
  if (drop_acks_.load() > 0) {
    drop_acks_.fetch_sub(1);
    return;
  }
  const std::string ack = {'>', 'a', static_cast<char>(kAckByte), 'a', '<'};
  write(ack);
}

void AsctecEmulator::append_frame(std::string& out, std::uint8_t desc, const std::uint8_t* payload, std::size_t n) {
  std::uint16_t crc = 0xFF;
  for (std::size_t i = 0; i < n; ++i) crc = crc_update(crc, payload[i]);
  bool corrupt = false;
  if (corrupt_.load() > 0) {
    corrupt_.fetch_sub(1);
    corrupt = true;
  }
  if (const std::uint32_t ppm = corrupt_ppm_.load(); ppm > 0) {
    corrupt_rng_ = corrupt_rng_ * 1664525u + 1013904223u;
    if ((corrupt_rng_ >> 8) % 1000000u < ppm) corrupt = true;
  }
  if (corrupt) {
    corrupted_.fetch_add(1);
    crc ^= 0x0100;
  }
  std::string f = ">*>";
  f += static_cast<char>(n & 0xFF);
  f += static_cast<char>(n >> 8);
  f += static_cast<char>(desc);
  f.append(reinterpret_cast<const char*>(payload), n);
  f += static_cast<char>(crc & 0xFF);
  f += static_cast<char>(crc >> 8);
  f += "<#<";
  if (truncate_.load() > 0) {
    truncate_.fetch_sub(1);
    f.resize(f.size() / 2);
  }
  out += f;
}

void AsctecEmulator::answer_poll(std::uint16_t mask, TimeNs now) {
  polls_.fetch_add(1);
  AsctecVehicleState st = source_(now);
  const int sw = serial_switch_.load();
  if (sw >= 0) st.rc_in[4] = sw != 0 ? 4095 : 0;
  serial_enabled_now_.store(st.rc_in[4] > 2047);
  const bool motors = st.motors_on >= 0 ? st.motors_on != 0 : motors_on_.load();
  std::string out;
  const int g = garbage_.exchange(0);
  for (int i = 0; i < g; ++i) {
    rng_ = rng_ * 1664525u + 1013904223u;
    out += static_cast<char>(rng_ >> 24);
  }
  std::uint8_t p[128];
  if ((mask & 0x0001) != 0) {  // LL_STATUS
    Writer w{p};
    w.i16(r(st.battery_v * 1000));
    w.i16(r(st.battery_v * 1000));
    w.i16(0);    // status
    w.i16(1000);  // cpu_load: the LL's control cycles per second
    w.u8(1);     // compass
    w.u8(ll_checksum_errors_);
    w.u8(st.flying && motors ? 1 : 0);
    w.u8(motors ? 1 : 0);
    w.i16(0);  // flight mode
    w.i16(static_cast<long>((now - boot_) / kNsPerS));
    if (wrong_.load() > 0) {
      wrong_.fetch_sub(1);
      append_frame(out, 0x02, p, 10);  // too short for an LL_STATUS
      append_frame(out, 0x7E, p, 4);   // a packet nobody asked for
    } else {
      append_frame(out, 0x02, p, w.n);
    }
  }
  if ((mask & 0x0002) != 0) {  // IMU_RAWDATA: plausible raw counts
    Writer w{p};
    w.i32(101325);
    for (int i = 0; i < 3; ++i) w.i16(r(st.gyro_rad_s[static_cast<std::size_t>(i)] * 1000));
    for (int i = 0; i < 3; ++i) w.i16(100 * (i + 1));
    for (int i = 0; i < 3; ++i) w.i16(r(st.acc_m_s2[static_cast<std::size_t>(i)] * 100));
    w.u16(2500);
    w.i32(3000);
    append_frame(out, 0x01, p, w.n);
  }
  if ((mask & 0x0004) != 0) {  // IMU_CALCDATA in the LL's units and axes
    Writer w{p};
    double heading = -st.yaw_rad * kRadToMilliDeg;
    while (heading < 0) heading += 360000.0;
    while (heading >= 360000.0) heading -= 360000.0;
    // The LL's axes as the CCNY asctec_mav_framework reads them: roll and yaw
    // opposite to ours, nick along our pitch; accelerations all opposite.
    w.i32(r(st.pitch_rad * kRadToMilliDeg));  // nick
    w.i32(r(-st.roll_rad * kRadToMilliDeg));
    w.i32(r(heading));
    const double to_units = 180.0 / kPi / 0.0154;
    w.i32(r(st.gyro_rad_s[1] * to_units));   // angvel nick
    w.i32(r(-st.gyro_rad_s[0] * to_units));  // angvel roll
    w.i32(r(-st.gyro_rad_s[2] * to_units));  // angvel yaw
    const long ax = r(-st.acc_m_s2[0] / kG * 10000), ay = r(-st.acc_m_s2[1] / kG * 10000),
               az = r(-st.acc_m_s2[2] / kG * 10000);
    w.i16(ax);  // acc_x_calib, y, z: what the LL firmware fills
    w.i16(ay);
    w.i16(az);
    w.i16(0);  // acc_x, y, z: left zero by the LL firmware
    w.i16(0);
    w.i16(0);
    w.i32(0);  // acc_angle_nick, roll, absolute value
    w.i32(0);
    w.i32(10000);
    for (int i = 0; i < 4; ++i) w.i32(0);  // Hx, Hy, Hz, mag_heading
    for (int i = 0; i < 3; ++i) w.i32(0);  // speed x, y, z
    w.i32(r(st.height_m * 1000));
    w.i32(r(st.climb_rate_m_s * 1000));
    w.i32(0);
    w.i32(0);
    append_frame(out, 0x03, p, w.n);
  }
  if ((mask & 0x0008) != 0) {  // RC_DATA: 33 bytes on the wire
    Writer w{p};
    for (int i = 0; i < 8; ++i) w.u16(st.rc_in[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 8; ++i) w.u16(st.rc_in[static_cast<std::size_t>(i)] / 2);
    w.u8(1);
    append_frame(out, 0x15, p, w.n);
  }
  if ((mask & 0x0010) != 0) {  // CTRL_OUT
    Writer w{p};
    const AsctecReceivedCommand c = last_command();
    w.i32(c.pitch);
    w.i32(c.roll);
    w.i32(c.yaw);
    w.i32(c.thrust);
    append_frame(out, 0x11, p, w.n);
  }
  write(out);
}

}  // namespace hal::sim
