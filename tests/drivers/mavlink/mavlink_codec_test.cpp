// MAVLink framing: v2 and v1, CRC_EXTRA, zero-trimming and extension fields,
// incompatibility flags, and every rejection with its reason and counter.
#include <catch2/catch.hpp>

#include <string>

#include "tests/drivers/mavlink/mavlink_test_support.hpp"

using namespace mavlink_test;

namespace {
Attitude attitude() {
  Attitude a;
  a.time_boot_ms = 5000;
  a.roll = 0.25f;
  a.pitch = -0.5f;
  a.yaw = 1.5f;
  a.rollspeed = 0.125f;
  a.pitchspeed = 0.0625f;
  a.yawspeed = -2.0f;
  return a;
}
Heartbeat heartbeat() {
  Heartbeat h;
  h.type = 2;
  h.autopilot = 0;
  h.base_mode = 0x81;
  h.custom_mode = 7;
  h.system_status = 4;
  h.mavlink_version = 3;
  return h;
}
// A v1 frame by hand: FE len seq sys comp msgid payload crc.
std::vector<std::uint8_t> v1_frame(std::uint8_t msgid, std::uint8_t crc_extra, const std::vector<std::uint8_t>& payload,
                                   std::uint8_t seq = 9) {
  std::vector<std::uint8_t> f = {kStxV1, static_cast<std::uint8_t>(payload.size()), seq, 42, 200, msgid};
  append(f, payload);
  std::uint16_t crc = crc_x25(f.data() + 1, f.size() - 1);
  crc = crc_x25(&crc_extra, 1, crc);
  f.push_back(static_cast<std::uint8_t>(crc & 0xFFu));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}
}  // namespace

TEST_CASE("the X.25 CRC gives the CRC-16/MCRF4XX check value") {
  const std::string s = "123456789";
  CHECK(crc_x25(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()) == 0x6F91);
}

TEST_CASE("a v2 frame carries its header fields and decodes to the message sent") {
  FrameHeader h;
  h.seq = 200;
  h.system_id = 7;
  h.component_id = 1;
  const auto bytes = frame_bytes(attitude(), h);
  REQUIRE(bytes.size() == kHeaderV2 + Attitude::kMaxLength + kCrcSize);
  CHECK(bytes[0] == kStxV2);
  CHECK(bytes[7] == Attitude::kId);
  MavlinkDecoder d;
  const auto ev = decode_all(d, bytes);
  REQUIRE(ev.size() == 1);
  REQUIRE(ev[0].kind == MavlinkEvent::frame);
  const Frame& f = ev[0].frame;
  CHECK(f.version == 2);
  CHECK(f.seq == 200);
  CHECK(f.system_id == 7);
  CHECK(f.component_id == 1);
  CHECK(f.msgid == Attitude::kId);
  CHECK_FALSE(f.is_signed);
  CHECK(f.auth == Auth::not_signed);
  Attitude out;
  REQUIRE(decode(f, out));
  CHECK(out == attitude());
  Heartbeat wrong;
  CHECK_FALSE(decode(f, wrong));  // another message's frame
  CHECK(d.frames() == 1);
  CHECK(d.garbage_bytes() == 0);
}

TEST_CASE("a message id above 255 travels in the v2 frame's three id bytes") {
  CameraImageCaptured c;
  c.time_utc = 1700000000000000ull;
  c.image_index = 12;
  c.capture_result = 1;
  c.file_url = text<205>("img/000012.png");
  const auto bytes = frame_bytes(c);
  CHECK(bytes[7] == (CameraImageCaptured::kId & 0xFF));
  CHECK(bytes[8] == (CameraImageCaptured::kId >> 8));
  CHECK(bytes[9] == 0);
  MavlinkDecoder d;
  const auto f = frames_of(decode_all(d, bytes));
  REQUIRE(f.size() == 1);
  CameraImageCaptured out;
  REQUIRE(decode(f[0].frame, out));
  CHECK(out == c);
}

TEST_CASE("trailing zero bytes of a payload are trimmed on send and read back as zero") {
  CommandLong c;
  c.target_system = 1;
  c.target_component = 1;
  c.command = 400;
  c.param1 = 1.0f;  // confirmation (the last byte) is 0: trimmed
  const auto bytes = frame_bytes(c);
  CHECK(bytes[1] == CommandLong::kMaxLength - 1);
  CHECK(bytes.size() == kHeaderV2 + CommandLong::kMaxLength - 1 + kCrcSize);
  MavlinkDecoder d;
  const auto f = frames_of(decode_all(d, bytes));
  REQUIRE(f.size() == 1);
  CHECK(f[0].frame.length == CommandLong::kMaxLength - 1);
  CommandLong out;
  out.confirmation = 77;  // overwritten by the zero the sender trimmed
  REQUIRE(decode(f[0].frame, out));
  CHECK(out == c);

  SECTION("an all-zero payload keeps one byte") {
    const auto zero = frame_bytes(MissionClearAll{});
    CHECK(zero[1] == 1);
    MavlinkDecoder d2;
    const auto f2 = frames_of(decode_all(d2, zero));
    REQUIRE(f2.size() == 1);
    MissionClearAll m;
    m.target_system = 5;
    REQUIRE(decode(f2[0].frame, m));
    CHECK(m == MissionClearAll{});
  }
}

TEST_CASE("extension fields a sender does not know read as zero") {
  // SYS_STATUS as an old sender writes it: only the 31 bytes before its extensions.
  SysStatus s;
  s.voltage_battery = 11800;
  s.battery_remaining = 55;
  s.onboard_control_sensors_present_extended = 0xFFFFFFFF;  // not sent below
  std::array<std::uint8_t, kMaxPayload> p{};
  pack(s, p.data());
  std::vector<std::uint8_t> f(kMaxFrameBytes);
  f.resize(encode_frame(FrameHeader{}, SysStatus::kId, SysStatus::kCrcExtra, p.data(), SysStatus::kMinLength, f.data(), f.size()));
  CHECK(f[1] == SysStatus::kMinLength);
  MavlinkDecoder d;
  const auto got = frames_of(decode_all(d, f));
  REQUIRE(got.size() == 1);
  SysStatus out;
  REQUIRE(decode(got[0].frame, out));
  CHECK(out.voltage_battery == 11800);
  CHECK(out.battery_remaining == 55);
  CHECK(out.onboard_control_sensors_present_extended == 0);
}

TEST_CASE("v1 frames are received, with their extension fields zero") {
  std::array<std::uint8_t, kMaxPayload> p{};
  pack(attitude(), p.data());
  const auto f = v1_frame(Attitude::kId, Attitude::kCrcExtra, {p.begin(), p.begin() + Attitude::kMinLength});
  MavlinkDecoder d;
  const auto got = frames_of(decode_all(d, f));
  REQUIRE(got.size() == 1);
  CHECK(got[0].frame.version == 1);
  CHECK(got[0].frame.seq == 9);
  CHECK(got[0].frame.system_id == 42);
  CHECK(got[0].frame.component_id == 200);
  Attitude out;
  REQUIRE(decode(got[0].frame, out));
  CHECK(out == attitude());

  SECTION("a v1 frame shorter than its message is refused") {
    MavlinkDecoder d2;
    const auto ev = decode_all(d2, v1_frame(Attitude::kId, Attitude::kCrcExtra, {p.begin(), p.begin() + 20}));
    CHECK(frames_of(ev).empty());
    CHECK(d2.errors(MavlinkError::bad_length) == 1);
  }
  SECTION("a v1 heartbeat with its mavlink_version field") {
    std::array<std::uint8_t, kMaxPayload> hp{};
    pack(heartbeat(), hp.data());
    MavlinkDecoder d3;
    const auto g = frames_of(decode_all(d3, v1_frame(Heartbeat::kId, Heartbeat::kCrcExtra, {hp.begin(), hp.begin() + 9})));
    REQUIRE(g.size() == 1);
    Heartbeat h;
    REQUIRE(decode(g[0].frame, h));
    CHECK(h == heartbeat());
  }
}

TEST_CASE("a frame with a wrong CRC is refused and counted, and the next frame still decodes") {
  auto bad = frame_bytes(attitude());
  bad[12] ^= 0x01;
  std::vector<std::uint8_t> stream = bad;
  append(stream, frame_bytes(heartbeat()));
  MavlinkDecoder d;
  const auto ev = decode_all(d, stream);
  CHECK(d.errors(MavlinkError::bad_crc) == 1);
  const auto f = frames_of(ev);
  REQUIRE(f.size() == 1);
  CHECK(f[0].frame.msgid == Heartbeat::kId);
  CHECK(d.frames() == 1);
  CHECK(ev.front().kind == MavlinkEvent::error);
  CHECK(ev.front().error == MavlinkError::bad_crc);
  CHECK(d.last_error() == MavlinkError::bad_crc);  // the heartbeat after it set no error
  CHECK(d.error().code() == hal::kit::Errc::invalid_data);
  CHECK(d.error().view() == "mavlink: bad crc");

  SECTION("the wrong CRC_EXTRA is a wrong CRC") {
    std::array<std::uint8_t, kMaxPayload> p{};
    pack(attitude(), p.data());
    std::vector<std::uint8_t> g(kMaxFrameBytes);
    g.resize(encode_frame(FrameHeader{}, Attitude::kId, Attitude::kCrcExtra + 1, p.data(), Attitude::kMaxLength, g.data(), g.size()));
    MavlinkDecoder d2;
    CHECK(frames_of(decode_all(d2, g)).empty());
    CHECK(d2.errors(MavlinkError::bad_crc) == 1);
  }
}

TEST_CASE("a frame cut short loses only itself: the frame after it decodes") {
  const auto whole = frame_bytes(attitude());
  std::vector<std::uint8_t> stream(whole.begin(), whole.begin() + 20);  // cut inside the payload
  append(stream, frame_bytes(heartbeat()));
  append(stream, frame_bytes(attitude()));
  MavlinkDecoder d;
  const auto f = frames_of(decode_all(d, stream));
  REQUIRE(f.size() == 2);
  CHECK(f[0].frame.msgid == Heartbeat::kId);
  CHECK(f[1].frame.msgid == Attitude::kId);
  CHECK(d.errors(MavlinkError::bad_crc) == 1);  // the cut frame took the heartbeat as its tail

  SECTION("at the end of a datagram a frame in progress is truncated, and what it held is decoded") {
    CameraImageCaptured big;  // a frame longer than the rest of the datagram
    big.file_url.fill('x');
    const auto long_frame = frame_bytes(big);
    std::vector<std::uint8_t> dgram = frame_bytes(heartbeat());
    dgram.insert(dgram.begin(), long_frame.begin(), long_frame.begin() + 30);
    MavlinkDecoder d2;
    const auto ev = decode_all(d2, dgram, true);
    CHECK(d2.errors(MavlinkError::truncated) == 1);
    const auto g = frames_of(ev);
    REQUIRE(g.size() == 1);
    CHECK(g[0].frame.msgid == Heartbeat::kId);
    CHECK(d2.pending() == 0);
    // The next datagram starts clean.
    CHECK(frames_of(decode_all(d2, frame_bytes(attitude()), true)).size() == 1);
  }
}

TEST_CASE("garbage between frames is counted once per run and the decoder resynchronises") {
  std::vector<std::uint8_t> stream;
  const std::vector<std::uint8_t> junk1 = {0x00, 0x55, 0xFD, 0x01, 0xFE, 0x13, 0x99};  // holds false STXs
  const std::vector<std::uint8_t> junk2 = {0xFD, 0xFD, 0xFD};
  append(stream, junk1);
  append(stream, frame_bytes(heartbeat()));
  append(stream, junk2);
  append(stream, frame_bytes(attitude()));
  append(stream, {0x01, 0x02, 0x03});
  append(stream, frame_bytes(heartbeat()));
  MavlinkDecoder d;
  const auto ev = decode_all(d, stream, true);
  const auto f = frames_of(ev);
  REQUIRE(f.size() == 3);
  CHECK(f[0].frame.msgid == Heartbeat::kId);
  CHECK(f[1].frame.msgid == Attitude::kId);
  CHECK(f[2].frame.msgid == Heartbeat::kId);
  CHECK(d.garbage_bytes() == junk1.size() + junk2.size() + 3);
  std::uint64_t errors = 0;
  for (auto n : d.error_counts()) errors += n;
  CHECK(errors >= 3);  // at least one per run, each with a reason
  CHECK(d.errors(MavlinkError::garbage) >= 1);
}

TEST_CASE("STX bytes inside a payload do not split the frame") {
  Attitude a = attitude();
  a.time_boot_ms = 0xFDFEFDFE;
  MavlinkDecoder d;
  const auto ev = decode_all(d, frame_bytes(a));
  REQUIRE(ev.size() == 1);
  Attitude out;
  REQUIRE(decode(ev[0].frame, out));
  CHECK(out.time_boot_ms == 0xFDFEFDFE);
}

TEST_CASE("an unknown incompatibility flag refuses the frame, and compatibility flags are ignored") {
  auto f = frame_bytes(heartbeat());
  f[2] = 0x02;
  fix_crc(f, Heartbeat::kCrcExtra);
  MavlinkDecoder d;
  CHECK(frames_of(decode_all(d, f)).empty());
  CHECK(d.errors(MavlinkError::unknown_incompat_flags) == 1);
  CHECK(std::string(to_string(MavlinkError::unknown_incompat_flags)) == "unknown incompat flags");

  FrameHeader h;
  h.compat_flags = 0xFF;
  MavlinkDecoder d2;
  const auto g = frames_of(decode_all(d2, frame_bytes(heartbeat(), h)));
  REQUIRE(g.size() == 1);
  CHECK(g[0].frame.compat_flags == 0xFF);
}

TEST_CASE("an unknown message id is counted and not passed through, unless a caller's table knows it") {
  std::array<std::uint8_t, 4> p = {1, 2, 3, 4};
  std::vector<std::uint8_t> f(kMaxFrameBytes);
  f.resize(encode_frame(FrameHeader{}, 12345, 99, p.data(), p.size(), f.data(), f.size()));
  std::vector<std::uint8_t> stream = f;
  append(stream, frame_bytes(heartbeat()));
  MavlinkDecoder d;
  const auto got = frames_of(decode_all(d, stream));
  REQUIRE(got.size() == 1);
  CHECK(got[0].frame.msgid == Heartbeat::kId);
  CHECK(d.errors(MavlinkError::unknown_message) == 1);

  const std::array<MessageInfo, 1> table = {MessageInfo{12345, 99, 4, 4, "CUSTOM"}};
  MavlinkDecoder custom(table);
  const auto g = frames_of(decode_all(custom, f));
  REQUIRE(g.size() == 1);
  CHECK(g[0].frame.msgid == 12345);
  CHECK(g[0].frame.payload[3] == 4);
}

TEST_CASE("a frame longer than its message is refused") {
  std::array<std::uint8_t, kMaxPayload> p{};
  p.fill(0x11);
  std::vector<std::uint8_t> f(kMaxFrameBytes);
  f.resize(encode_frame(FrameHeader{}, Heartbeat::kId, Heartbeat::kCrcExtra, p.data(), Heartbeat::kMaxLength + 1, f.data(), f.size()));
  MavlinkDecoder d;
  CHECK(frames_of(decode_all(d, f)).empty());
  CHECK(d.errors(MavlinkError::bad_length) == 1);
}

TEST_CASE("the encoder refuses a buffer too small, a payload too long and a 25-bit id") {
  std::array<std::uint8_t, kMaxFrameBytes> out{};
  std::array<std::uint8_t, 300> p{};
  p.fill(1);
  CHECK(encode(attitude(), FrameHeader{}, out.data(), kHeaderV2 + Attitude::kMaxLength + 1) == 0);
  CHECK(encode(attitude(), FrameHeader{}, out.data(), kHeaderV2 + Attitude::kMaxLength + 2) == kHeaderV2 + Attitude::kMaxLength + 2);
  CHECK(encode_frame(FrameHeader{}, 0, 0, p.data(), 256, out.data(), out.size()) == 0);
  CHECK(encode_frame(FrameHeader{}, 1u << 24, 0, p.data(), 4, out.data(), out.size()) == 0);
}

TEST_CASE("a caller that feeds on without draining gets every event later") {
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 20; ++i) {
    auto f = frame_bytes(attitude());
    if (i % 3 == 0) f[15] ^= 0x40;  // bad CRC
    append(stream, f);
    append(stream, {0x07, 0xFD});
  }
  MavlinkDecoder d;
  std::size_t frames = 0;
  for (std::uint8_t b : stream) {
    if (d.feed(b) == MavlinkEvent::frame) ++frames;  // next() never called
    CHECK(d.pending() <= kMaxFrameBytes);
  }
  for (MavlinkEvent e = d.flush(); e != MavlinkEvent::none; e = d.flush()) {
    if (e == MavlinkEvent::frame) ++frames;
  }
  CHECK(frames == 13);
  CHECK(d.frames() == 13);
  CHECK(d.errors(MavlinkError::bad_crc) == 7);
}
