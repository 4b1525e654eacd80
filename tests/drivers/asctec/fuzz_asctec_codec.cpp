// libFuzzer target for the AscTec codec: frames, acks and payload parsers on
// arbitrary bytes, and the decoder's resynchronisation after bad frames.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "drivers/asctec/asctec_codec.hpp"

using namespace drivers::asctec;

namespace {

std::size_t encode_frame(const AsctecFrame& f, std::uint8_t* out) {
  std::size_t n = 0;
  out[n++] = '>';
  out[n++] = '*';
  out[n++] = '>';
  out[n++] = static_cast<std::uint8_t>(f.length & 0xFFu);
  out[n++] = static_cast<std::uint8_t>(f.length >> 8);
  out[n++] = f.descriptor;
  std::memcpy(out + n, f.payload.data(), f.length);
  n += f.length;
  const std::uint16_t crc = asctec_crc(f.payload.data(), f.length);
  out[n++] = static_cast<std::uint8_t>(crc & 0xFFu);
  out[n++] = static_cast<std::uint8_t>(crc >> 8);
  out[n++] = '<';
  out[n++] = '#';
  out[n++] = '<';
  return n;
}

void check_payload(const AsctecFrame& f) {
  if (f.length > kMaxPayload) __builtin_trap();
  msg::BatteryVoltageSample b;
  msg::FlightStateSample s;
  msg::AttitudeSample a;
  msg::ImuSample imu;
  msg::HeightSample h;
  msg::ImuRawSample raw;
  msg::RcSample rc;
  msg::ControlOutputSample c;
  // Every parser on every payload: each must refuse what is too short.
  const bool ok_ll = parse_ll_status(f.payload.data(), f.length, 0, b, s);
  const bool ok_calc = parse_imu_calcdata(f.payload.data(), f.length, 0, a, imu, h);
  parse_imu_rawdata(f.payload.data(), f.length, 0, raw);
  parse_rc_data(f.payload.data(), f.length, 0, 2048, rc);
  parse_ctrl_out(f.payload.data(), f.length, 0, c);
  if (ok_ll != (f.length >= kLlStatusSize) || ok_calc != (f.length >= kImuCalcDataSize)) __builtin_trap();
  if (ok_calc && !(a.yaw_rad > -3.15 && a.yaw_rad < 3.15)) __builtin_trap();
}

// A known good LL_STATUS frame whose CRC bytes are none of '<', '>', 'a':
// then no frame or ack can end inside it except at its own last byte.
struct Marker {
  std::array<std::uint8_t, kMaxFrameBytes> bytes{};
  std::size_t size = 0;
  Marker() {
    AsctecFrame f;
    f.descriptor = kDescLlStatus;
    f.length = kLlStatusSize;
    for (std::uint8_t seed = 0;; ++seed) {
      for (std::size_t i = 0; i < f.length; ++i) f.payload[i] = static_cast<std::uint8_t>(0x40 + (i * 7 + seed) % 60);
      size = encode_frame(f, bytes.data());
      const std::uint8_t lo = bytes[size - 5], hi = bytes[size - 4];
      auto bad = [](std::uint8_t c) { return c == '<' || c == '>' || c == 'a'; };
      if (!bad(lo) && !bad(hi)) break;
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // 1. Arbitrary bytes: every frame decoded is really in the input, every
  //    parser copes with its payload, and draining leaves nothing behind.
  std::vector<std::uint16_t> events;  // kind, and the frame's length
  {
    AsctecDecoder d;
    std::uint64_t frames = 0;
    std::array<std::uint8_t, kMaxFrameBytes> again{};
    for (std::size_t i = 0; i < size; ++i) {
      for (AsctecEvent e = d.feed(data[i]); e != AsctecEvent::none; e = d.next()) {
        events.push_back(static_cast<std::uint16_t>(e));
        if (e != AsctecEvent::frame) continue;
        events.push_back(d.frame().length);
        ++frames;
        const AsctecFrame& f = d.frame();
        check_payload(f);
        // It ends where the stream says: before the bytes not yet decoded.
        const std::size_t n = encode_frame(f, again.data());
        const std::size_t end = i + 1 - d.pending();
        if (end < n || std::memcmp(data + end - n, again.data(), n) != 0) __builtin_trap();
      }
      if (d.pending() != 0) __builtin_trap();
    }
    if (frames != d.frames()) __builtin_trap();
  }
  // 1b. A caller that feeds on without always draining next() gets the same
  //     events, only later: nothing is lost and the buffer does not overflow.
  {
    AsctecDecoder d;
    std::vector<std::uint16_t> late;
    auto take = [&](AsctecEvent e) {
      late.push_back(static_cast<std::uint16_t>(e));
      if (e == AsctecEvent::frame) late.push_back(d.frame().length);
    };
    for (std::size_t i = 0; i < size; ++i) {
      const AsctecEvent e = d.feed(data[i]);
      if (e != AsctecEvent::none) take(e);
      if ((data[i] & 1u) != 0) {
        for (AsctecEvent n = d.next(); n != AsctecEvent::none; n = d.next()) take(n);
      }
      if (d.pending() > kMaxFrameBytes) __builtin_trap();
    }
    for (AsctecEvent n = d.next(); n != AsctecEvent::none; n = d.next()) take(n);
    if (late != events) __builtin_trap();
  }
  // 2. Whatever comes before it (here: the input without '<', so nothing in
  //    it can end a frame), a good frame followed by quiet bytes is decoded:
  //    a bad frame never takes the good one down with it.
  {
    static const Marker marker;
    std::vector<std::uint8_t> stream;
    stream.reserve(size + marker.size + 2 * kMaxFrameBytes);
    for (std::size_t i = 0; i < size; ++i) {
      if (data[i] != '<') stream.push_back(data[i]);
    }
    const std::size_t marker_end = stream.size() + marker.size;
    stream.insert(stream.end(), marker.bytes.begin(), marker.bytes.begin() + static_cast<long>(marker.size));
    stream.resize(stream.size() + 2 * kMaxFrameBytes, 0);
    AsctecDecoder d;
    bool found = false;
    for (std::size_t i = 0; i < stream.size(); ++i) {
      for (AsctecEvent e = d.feed(stream[i]); e != AsctecEvent::none; e = d.next()) {
        // A frame ending anywhere else cannot hold the marker's bytes (the
        // one ending there may be a bad frame whose CRC happens to fit).
        if (e == AsctecEvent::frame && i + 1 - d.pending() == marker_end) found = true;
      }
    }
    if (!found) __builtin_trap();
  }
  if (size >= 10) {
    AttitudeCommand cmd;
    cmd.roll_rad = static_cast<std::int8_t>(data[0]) * 0.01;
    cmd.pitch_rad = static_cast<std::int8_t>(data[1]) * 0.01;
    cmd.yaw_rate_rad_s = static_cast<std::int8_t>(data[2]) * 0.05;
    cmd.thrust = data[3] / 128.0;
    const CtrlInput ci = to_ctrl_input(cmd, CommandScale{2293.578, 460.37235, 4095.0, -1.0, 1.0, 1.0});
    if (ci.pitch < -2047 || ci.pitch > 2047 || ci.thrust < 0 || ci.thrust > 4095) __builtin_trap();
    std::uint8_t out[20];
    if (encode_ctrl_input(ci, out) != 17) __builtin_trap();
  }
  return 0;
}
