#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/asctec/asctec_codec.hpp"

using namespace drivers::asctec;

namespace {
constexpr double kDeg = 3.141592653589793 / 180.0;

void put16(std::vector<std::uint8_t>& v, int x) {
  const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(x));
  v.push_back(static_cast<std::uint8_t>(u));
  v.push_back(static_cast<std::uint8_t>(u >> 8));
}
void put32(std::vector<std::uint8_t>& v, long x) {
  const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(x));
  for (int i = 0; i < 4; ++i) v.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
}
std::vector<std::uint8_t> frame(std::uint8_t desc, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> f = {'>', '*', '>'};
  put16(f, static_cast<int>(payload.size()));
  f.push_back(desc);
  f.insert(f.end(), payload.begin(), payload.end());
  put16(f, asctec_crc(payload.data(), payload.size()));
  f.insert(f.end(), {'<', '#', '<'});
  return f;
}
std::vector<std::uint8_t> ll_status_payload() {
  std::vector<std::uint8_t> p;
  put16(p, 11850);  // battery 1 [mV]
  put16(p, 11700);
  put16(p, 3);      // status
  put16(p, 998);    // cpu load: control cycles per second
  p.insert(p.end(), {1, 7, 1, 1});  // compass, chksum errors, flying, motors
  put16(p, 5);      // flight mode
  put16(p, 321);    // up time
  return p;
}
struct Events {
  std::vector<AsctecEvent> ev;
  std::vector<AsctecFrame> frames;
};
Events feed(AsctecDecoder& d, const std::vector<std::uint8_t>& bytes) {
  Events out;
  for (const std::uint8_t b : bytes) {
    for (AsctecEvent e = d.feed(b); e != AsctecEvent::none; e = d.next()) {
      out.ev.push_back(e);
      if (e == AsctecEvent::frame) out.frames.push_back(d.frame());
    }
    REQUIRE(d.pending() == 0u);
  }
  return out;
}
std::vector<std::uint8_t> operator+(std::vector<std::uint8_t> a, const std::vector<std::uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
std::vector<std::uint8_t> cut(const std::vector<std::uint8_t>& f, std::size_t n) { return {f.begin(), f.begin() + static_cast<long>(n)}; }
std::vector<std::uint8_t> numbered_payload(std::size_t n, std::uint8_t first) {
  std::vector<std::uint8_t> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(first + i % 50);  // no '<' or '>' in it
  return p;
}
std::vector<std::uint8_t> calcdata(long nick, long roll, long heading, long w_nick, long w_roll, long w_yaw, int ax,
                                   int ay, int az, long height, long dheight) {
  std::vector<std::uint8_t> p;
  put32(p, nick);
  put32(p, roll);
  put32(p, heading);
  put32(p, w_nick);
  put32(p, w_roll);
  put32(p, w_yaw);
  put16(p, ax);  // acc_x_calib, y, z
  put16(p, ay);
  put16(p, az);
  for (int i = 0; i < 3; ++i) put16(p, 0);  // acc_x, y, z: the LL firmware leaves them zero
  for (int i = 0; i < 3 + 4 + 3; ++i) put32(p, 0);
  put32(p, height);
  put32(p, dheight);
  put32(p, 0);
  put32(p, 0);
  REQUIRE(p.size() == kImuCalcDataSize);
  return p;
}
}  // namespace

TEST_CASE("the CRC matches the protocol's check values") {
  const char* s = "123456789";
  const auto* b = reinterpret_cast<const std::uint8_t*>(s);
  CHECK(asctec_crc(b, 9) == 0x9DB8);
  CHECK(asctec_crc(b, 9, 0xFFFF) == 0x6F91);  // the same update seeded as X.25
}

TEST_CASE("a poll carries both bytes of its mask") {
  std::uint8_t out[8];
  REQUIRE(encode_poll(0x0805, out) == 6u);
  CHECK(std::memcmp(out, ">*>p\x05\x08", 6) == 0);
}

TEST_CASE("the emergency stop is >*>me") {
  std::uint8_t out[8];
  REQUIRE(encode_emergency_stop(out) == 5u);
  CHECK(std::memcmp(out, ">*>me", 5) == 0);
}

TEST_CASE("CTRL_INPUT is encoded with its wrapping checksum") {
  CtrlInput c;
  c.pitch = 100;
  c.roll = -200;
  c.yaw = 0;
  c.thrust = 2000;
  c.ctrl = 0x0F;
  // 100 - 200 + 0 + 2000 + 15 + 0xAAAA = 0xB225
  CHECK(static_cast<std::uint16_t>(c.checksum()) == 0xB225);
  std::uint8_t out[20];
  REQUIRE(encode_ctrl_input(c, out) == 17u);
  const std::uint8_t want[17] = {'>', '*', '>', 'd', 'i', 100, 0, 0x38, 0xFF, 0, 0, 0xD0, 0x07, 0x0F, 0, 0x25, 0xB2};
  CHECK(std::memcmp(out, want, 17) == 0);
  // Wraps past 16 bits.
  c.pitch = 2047;
  c.roll = 2047;
  c.yaw = 2047;
  c.thrust = 4095;
  c.ctrl = 0x0F;
  CHECK(static_cast<std::uint16_t>(c.checksum()) == ((2047 * 3 + 4095 + 15 + 0xAAAA) & 0xFFFF));
}

TEST_CASE("SI commands map to device units with the scale's signs, clamped, and back") {
  // The CCNY framework's numbers (firmware/vehicles/pelican.yaml has the same).
  const CommandScale scale{2293.578, 460.37235, 4095.0, -1.0, 1.0, 1.0};
  AttitudeCommand c;
  c.pitch_rad = 0.25;       // nose down: same sign on the wire
  c.roll_rad = 0.25;        // right side down: opposite sign on the wire
  c.yaw_rate_rad_s = 1.0;   // counter-clockwise: same sign on the wire
  c.thrust = 0.5;
  const CtrlInput a = to_ctrl_input(c, scale);
  CHECK(a.pitch == 573);    // 0.25 * 2293.578 = 573.39
  CHECK(a.roll == -573);
  CHECK(a.yaw == 460);
  CHECK(a.thrust == 2048);  // 2047.5 rounds up
  CHECK(a.ctrl == 0x0F);
  const AttitudeCommand back = from_ctrl_input(a, scale);
  CHECK(back.pitch_rad == Approx(0.25).margin(0.5 / 2293.578));
  CHECK(back.roll_rad == Approx(0.25).margin(0.5 / 2293.578));
  CHECK(back.yaw_rate_rad_s == Approx(1.0).margin(0.5 / 460.37235));
  CHECK(back.thrust == Approx(0.5).margin(0.5 / 4095));
  CHECK(back.enable_pitch);
  CHECK(back.enable_thrust);
  c.pitch_rad = -5.0;
  c.roll_rad = std::nan("");
  c.thrust = 3.0;
  c.enable_yaw = false;
  const CtrlInput b = to_ctrl_input(c, scale);
  CHECK(b.pitch == -2047);
  CHECK(b.roll == 0);
  CHECK(b.thrust == 4095);
  CHECK(b.ctrl == 0x0B);
  c.thrust = -1.0;
  CHECK(to_ctrl_input(c, scale).thrust == 0);
  CHECK_FALSE(from_ctrl_input(b, scale).enable_yaw);
}

TEST_CASE("full stick is about 51 degrees of roll and pitch and 255 degrees/s of yaw rate at the CCNY scale") {
  const CommandScale scale{2293.578, 460.37235, 4095.0, -1.0, 1.0, 1.0};
  CtrlInput full;
  full.pitch = kStickMax;
  full.yaw = kStickMax;
  const AttitudeCommand c = from_ctrl_input(full, scale);
  CHECK(c.pitch_rad * 180 / 3.14159265358979 == Approx(51.14).margin(0.01));
  CHECK(c.yaw_rate_rad_s * 180 / 3.14159265358979 == Approx(254.8).margin(0.1));
}

TEST_CASE("an LL_STATUS frame decodes to battery and flight state") {
  AsctecDecoder d;
  const Events e = feed(d, frame(kDescLlStatus, ll_status_payload()));
  REQUIRE(e.ev == std::vector<AsctecEvent>{AsctecEvent::frame});
  const AsctecFrame& f = e.frames[0];
  CHECK(f.descriptor == kDescLlStatus);
  REQUIRE(f.length == kLlStatusSize);
  msg::BatteryVoltageSample b;
  msg::FlightStateSample s;
  REQUIRE(parse_ll_status(f.payload.data(), f.length, 42, b, s));
  CHECK(b.t_ns == 42);
  CHECK(b.voltage_v == Approx(11.85));
  CHECK(b.voltage2_v == Approx(11.70));
  CHECK(s.status == 3);
  CHECK(s.cpu_cycles_per_s == 998);
  CHECK(s.compass_enabled);
  CHECK(s.command_checksum_errors == 7);
  CHECK(s.flying);
  CHECK(s.motors_on);
  CHECK(s.flight_mode == 5);
  CHECK(s.up_time_s == 321);
  CHECK_FALSE(parse_ll_status(f.payload.data(), 15, 0, b, s));
}

TEST_CASE("a CRC error anywhere in the payload is caught") {
  // (One public driver checks LL_STATUS's CRC over 2 bytes only.)
  for (std::size_t i = 0; i < kLlStatusSize; ++i) {
    std::vector<std::uint8_t> f = frame(kDescLlStatus, ll_status_payload());
    f[6 + i] ^= 0x10;
    AsctecDecoder d;
    CHECK(feed(d, f).ev == std::vector<AsctecEvent>{AsctecEvent::error});
    CHECK(d.errors(AsctecError::bad_crc) == 1u);
    CHECK(d.last_error() == AsctecError::bad_crc);
    CHECK(d.error().code() == hal::kit::Errc::invalid_data);
    CHECK(d.error().view() == "asctec: bad crc");
  }
}

TEST_CASE("garbage before a frame is counted once and the frame decodes") {
  AsctecDecoder d;
  std::vector<std::uint8_t> bytes = {0x00, 0x13, '>', '#', 0xFF, '>', '*', 0x01};
  const auto f = frame(kDescLlStatus, ll_status_payload());
  bytes.insert(bytes.end(), f.begin(), f.end());
  const Events e = feed(d, bytes);
  CHECK(e.ev == std::vector<AsctecEvent>{AsctecEvent::error, AsctecEvent::frame});
  CHECK(d.errors(AsctecError::garbage) == 1u);
  CHECK(d.garbage_bytes() == 8u);
}

TEST_CASE("a cut frame followed by a good frame yields the good frame, wherever the cut falls") {
  const auto good = frame(kDescLlStatus, ll_status_payload());
  for (std::size_t n = 1; n < good.size(); ++n) {
    INFO("cut after " << n << " of " << good.size() << " bytes");
    AsctecDecoder d;
    const Events e = feed(d, cut(good, n) + good);
    // One error for the cut frame (its remains are not a second one), then the frame.
    CHECK(e.ev == std::vector<AsctecEvent>{AsctecEvent::error, AsctecEvent::frame});
    REQUIRE(e.frames.size() == 1u);
    CHECK(e.frames[0].descriptor == kDescLlStatus);
    CHECK(std::vector<std::uint8_t>(e.frames[0].payload.begin(), e.frames[0].payload.begin() + e.frames[0].length) ==
          ll_status_payload());
    CHECK(d.frames() == 1u);
  }
}

TEST_CASE("frames swallowed whole by a long cut frame are found again, in order") {
  // A cut IMU_CALCDATA (92-byte payload) takes the next frames as its payload;
  // when its trailer is missing, the decoder re-scans the bytes it took.
  const auto calc = frame(kDescImuCalcData, numbered_payload(kImuCalcDataSize, 0x40));
  const auto status = frame(kDescLlStatus, numbered_payload(kLlStatusSize, 0x01));
  const auto ctrl = frame(kDescCtrlOut, numbered_payload(kCtrlOutSize, 0x70));
  const std::vector<std::uint8_t> ack = {'>', 'a', 'i', 'a', '<'};
  AsctecDecoder d;
  const Events e = feed(d, cut(calc, 20) + status + ack + ctrl + calc + status);
  REQUIRE(e.frames.size() == 4u);
  CHECK(e.frames[0].descriptor == kDescLlStatus);
  CHECK(e.frames[1].descriptor == kDescCtrlOut);
  CHECK(e.frames[2].descriptor == kDescImuCalcData);
  CHECK(e.frames[3].descriptor == kDescLlStatus);
  CHECK(e.ev == std::vector<AsctecEvent>{AsctecEvent::error, AsctecEvent::frame, AsctecEvent::ack,
                                         AsctecEvent::frame, AsctecEvent::frame, AsctecEvent::frame});
  CHECK(d.acks() == 1u);
  CHECK(d.errors(AsctecError::bad_trailer) + d.errors(AsctecError::bad_crc) == 1u);
}

TEST_CASE("events not drained with next() come out later, none lost") {
  const auto calc = frame(kDescImuCalcData, numbered_payload(kImuCalcDataSize, 0x40));
  const auto status = frame(kDescLlStatus, numbered_payload(kLlStatusSize, 0x01));
  const std::vector<std::uint8_t> ack = {'>', 'a', 'i', 'a', '<'};
  const auto bytes = cut(calc, 20) + status + ack + status + ack + status + calc;
  AsctecDecoder d;
  std::vector<AsctecEvent> ev;
  for (const std::uint8_t b : bytes) {  // never calls next() while feeding
    const AsctecEvent e = d.feed(b);
    if (e != AsctecEvent::none) ev.push_back(e);
  }
  for (AsctecEvent e = d.next(); e != AsctecEvent::none; e = d.next()) ev.push_back(e);
  CHECK(ev == std::vector<AsctecEvent>{AsctecEvent::error, AsctecEvent::frame, AsctecEvent::ack,
                                       AsctecEvent::frame, AsctecEvent::ack, AsctecEvent::frame,
                                       AsctecEvent::frame});
  CHECK(d.pending() == 0u);
}

TEST_CASE("a frame cut inside its header does not take the next frame's start with it") {
  const auto good = frame(kDescLlStatus, ll_status_payload());
  // ">*>" then the next frame: its '>' '*' become an impossible length.
  AsctecDecoder d;
  const Events e = feed(d, cut(good, 3) + good + good);
  CHECK(d.errors(AsctecError::bad_length) == 1u);
  CHECK(e.frames.size() == 2u);
}

TEST_CASE("an impossible length is rejected without reading it") {
  AsctecDecoder d;
  std::vector<std::uint8_t> bytes = {'>', '*', '>', 0xFF, 0xFF, 0x02};
  const auto good = frame(kDescLlStatus, ll_status_payload());
  bytes.insert(bytes.end(), good.begin(), good.end());
  const Events e = feed(d, bytes);
  CHECK(d.errors(AsctecError::bad_length) == 1u);
  CHECK(e.frames.size() == 1u);
}

TEST_CASE("acknowledgements are decoded between frames") {
  AsctecDecoder d;
  std::vector<std::uint8_t> bytes = {'>', 'a', 'i', 'a', '<'};
  const auto good = frame(kDescLlStatus, ll_status_payload());
  bytes.insert(bytes.end(), good.begin(), good.end());
  bytes.insert(bytes.end(), {'>', 'a', 0x17, 'x', '<'});  // broken ack
  const Events e = feed(d, bytes);
  REQUIRE(e.ev.size() >= 3u);
  CHECK(e.ev[0] == AsctecEvent::ack);
  CHECK(e.ev[1] == AsctecEvent::frame);
  CHECK(e.ev[2] == AsctecEvent::error);
  CHECK(d.errors(AsctecError::bad_ack) == 1u);
  CHECK(d.acks() == 1u);
}

TEST_CASE("RC_DATA trusts the length field and reports the channel-5 serial switch") {
  std::vector<std::uint8_t> p;
  for (int i = 0; i < 8; ++i) put16(p, i == 4 ? 4000 : 100 * i);
  for (int i = 0; i < 8; ++i) put16(p, 50 * i);
  p.push_back(1);
  REQUIRE(p.size() == 33u);
  msg::RcSample rc;
  REQUIRE(parse_rc_data(p.data(), p.size(), 7, 2048, rc));
  CHECK(rc.channels_in[2] == 200);
  CHECK(rc.channels_in[4] == 4000);
  CHECK(rc.channels_out[7] == 350);
  CHECK(rc.lock == 1);
  CHECK(rc.serial_enabled);
  p[8] = 0;  // channel 5 low byte
  p[9] = 0;
  REQUIRE(parse_rc_data(p.data(), p.size(), 7, 2048, rc));
  CHECK_FALSE(rc.serial_enabled);
  CHECK_FALSE(parse_rc_data(p.data(), 32, 7, 2048, rc));  // 32 is not enough
  p.push_back(0);  // a longer packet (a padded struct) still parses
  CHECK(parse_rc_data(p.data(), p.size(), 7, 2048, rc));
}

TEST_CASE("IMU_CALCDATA angles map to roll, pitch, yaw in the body frame, sign by sign") {
  msg::AttitudeSample a;
  msg::ImuSample imu;
  msg::HeightSample h;
  SECTION("nick keeps its sign as pitch") {
    const auto p = calcdata(10000, 0, 0, 0, 0, 0, 0, 0, -10000, 0, 0);
    REQUIRE(parse_imu_calcdata(p.data(), p.size(), 1, a, imu, h));
    CHECK(a.pitch_rad == Approx(10 * kDeg));
    CHECK(a.roll_rad == Approx(0.0).margin(1e-12));
    CHECK(a.yaw_rad == Approx(0.0).margin(1e-12));
  }
  SECTION("the LL's roll is opposite to ours") {
    const auto p = calcdata(0, 5000, 0, 0, 0, 0, 0, 0, -10000, 0, 0);
    REQUIRE(parse_imu_calcdata(p.data(), p.size(), 1, a, imu, h));
    CHECK(a.roll_rad == Approx(-5 * kDeg));
    CHECK(a.pitch_rad == Approx(0.0).margin(1e-12));
  }
  SECTION("a clockwise heading is negative yaw, wrapped to (-pi, pi]") {
    auto p = calcdata(0, 0, 90000, 0, 0, 0, 0, 0, -10000, 0, 0);
    REQUIRE(parse_imu_calcdata(p.data(), p.size(), 1, a, imu, h));
    CHECK(a.yaw_rad == Approx(-90 * kDeg));
    p = calcdata(0, 0, 270000, 0, 0, 0, 0, 0, -10000, 0, 0);
    REQUIRE(parse_imu_calcdata(p.data(), p.size(), 1, a, imu, h));
    CHECK(a.yaw_rad == Approx(90 * kDeg));
    p = calcdata(0, 0, 180000, 0, 0, 0, 0, 0, -10000, 0, 0);
    REQUIRE(parse_imu_calcdata(p.data(), p.size(), 1, a, imu, h));
    CHECK(a.yaw_rad == Approx(180 * kDeg));
  }
  SECTION("body rates: nick rate keeps its sign, roll and yaw rates flip") {
    const auto p = calcdata(0, 0, 0, 1000, 2000, 3000, 0, 0, -10000, 0, 0);
    REQUIRE(parse_imu_calcdata(p.data(), p.size(), 1, a, imu, h));
    CHECK(imu.gyro_rad_s[0] == Approx(-2000 * 0.0154 * kDeg));
    CHECK(imu.gyro_rad_s[1] == Approx(1000 * 0.0154 * kDeg));
    CHECK(imu.gyro_rad_s[2] == Approx(-3000 * 0.0154 * kDeg));
  }
  SECTION("accelerations all flip: level at rest (acc_z = -1 g) reads +g up") {
    const auto p = calcdata(0, 0, 0, 0, 0, 0, 5000, 2500, -10000, 0, 0);
    REQUIRE(parse_imu_calcdata(p.data(), p.size(), 1, a, imu, h));
    CHECK(imu.acc_m_s2[0] == Approx(-0.5 * 9.80665));
    CHECK(imu.acc_m_s2[1] == Approx(-0.25 * 9.80665));
    CHECK(imu.acc_m_s2[2] == Approx(9.80665));
  }
  SECTION("height and climb rate in metres, up positive") {
    const auto p = calcdata(0, 0, 0, 0, 0, 0, 0, 0, -10000, 1500, -200);
    REQUIRE(parse_imu_calcdata(p.data(), p.size(), 99, a, imu, h));
    CHECK(h.height_m == Approx(1.5));
    CHECK(h.climb_rate_m_s == Approx(-0.2));
    CHECK(h.t_ns == 99);
  }
  const auto p = calcdata(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0);
  CHECK_FALSE(parse_imu_calcdata(p.data(), 91, 1, a, imu, h));
}

TEST_CASE("IMU_RAWDATA and CTRL_OUT keep their device values") {
  std::vector<std::uint8_t> p;
  put32(p, 100123);
  for (int i = 0; i < 9; ++i) put16(p, -100 - i);
  put16(p, 2500);
  put32(p, 70000);
  REQUIRE(p.size() == kImuRawDataSize);
  msg::ImuRawSample raw;
  REQUIRE(parse_imu_rawdata(p.data(), p.size(), 3, raw));
  CHECK(raw.pressure == 100123);
  CHECK(raw.gyro[0] == -100);
  CHECK(raw.mag[2] == -105);
  CHECK(raw.acc[2] == -108);
  CHECK(raw.temp_gyro == 2500);
  CHECK(raw.temp_adc == 70000u);
  std::vector<std::uint8_t> c;
  put32(c, -1);
  put32(c, 2);
  put32(c, -3);
  put32(c, 4000);
  msg::ControlOutputSample out;
  REQUIRE(parse_ctrl_out(c.data(), c.size(), 3, out));
  CHECK(out.nick == -1);
  CHECK(out.thrust == 4000);
}

// IMU_CALCDATA as the public AscTec SDK declares it (struct IMU_CALCDATA,
// packed, little endian), field by field: the accelerations the LL firmware
// fills are acc_x_calib, acc_y_calib, acc_z_calib; acc_x/y/z stay zero.
TEST_CASE("IMU_CALCDATA laid out as the SDK's struct: the accelerations come from the calibrated fields") {
  struct Field {
    const char* name;
    std::size_t offset, size;
    long value;
  };
  const Field fields[] = {
      {"angle_nick", 0, 4, 0},          {"angle_roll", 4, 4, 0},         {"angle_yaw", 8, 4, 0},
      {"angvel_nick", 12, 4, 0},        {"angvel_roll", 16, 4, 0},       {"angvel_yaw", 20, 4, 0},
      {"acc_x_calib", 24, 2, 1200},     {"acc_y_calib", 26, 2, -800},    {"acc_z_calib", 28, 2, -9950},
      {"acc_x", 30, 2, 0},              {"acc_y", 32, 2, 0},             {"acc_z", 34, 2, 0},
      {"acc_angle_nick", 36, 4, 6870},  {"acc_angle_roll", 40, 4, -4580}, {"acc_absolute_value", 44, 4, 10060},
      {"Hx", 48, 4, 310},               {"Hy", 52, 4, -120},             {"Hz", 56, 4, 900},
      {"mag_heading", 60, 4, 123456},   {"speed_x", 64, 4, 17},          {"speed_y", 68, 4, -3},
      {"speed_z", 72, 4, 5},            {"height", 76, 4, 2345},         {"dheight", 80, 4, -150},
      {"dheight_reference", 84, 4, 7}, {"height_reference", 88, 4, 2300},
  };
  std::vector<std::uint8_t> p(kImuCalcDataSize, 0);
  for (const Field& f : fields) {
    INFO(f.name);
    REQUIRE(f.offset + f.size <= p.size());
    const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(f.value));
    for (std::size_t b = 0; b < f.size; ++b) p[f.offset + b] = static_cast<std::uint8_t>(u >> (8 * b));
  }
  msg::AttitudeSample a;
  msg::ImuSample imu;
  msg::HeightSample h;
  REQUIRE(parse_imu_calcdata(p.data(), p.size(), 5, a, imu, h));
  // 10000 = 1 g, the LL's axes opposite to ours on all three.
  CHECK(imu.acc_m_s2[0] == Approx(-0.12 * 9.80665));
  CHECK(imu.acc_m_s2[1] == Approx(0.08 * 9.80665));
  CHECK(imu.acc_m_s2[2] == Approx(0.995 * 9.80665));
  CHECK(h.height_m == Approx(2.345));
  CHECK(h.climb_rate_m_s == Approx(-0.15));
}
