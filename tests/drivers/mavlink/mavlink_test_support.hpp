#pragma once
// Helpers for the MAVLink codec tests: feed bytes, collect every event.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/mavlink/mavlink_codec.hpp"
#include "drivers/mavlink/mavlink_messages.hpp"

namespace mavlink_test {

using namespace drivers::mavlink;

struct Event {
  MavlinkEvent kind = MavlinkEvent::none;
  MavlinkError error = MavlinkError::none;
  Frame frame;  // for kFrame and kRejected
};

// Feeds every byte and drains next() after each; with `flush`, ends the input
// as a datagram does.
inline std::vector<Event> decode_all(MavlinkDecoder& d, const std::vector<std::uint8_t>& bytes, bool flush = false) {
  std::vector<Event> out;
  auto take = [&](MavlinkEvent e) {
    Event ev;
    ev.kind = e;
    if (e == MavlinkEvent::frame || e == MavlinkEvent::rejected) ev.frame = d.frame();
    if (e != MavlinkEvent::frame) ev.error = d.last_error();
    out.push_back(ev);
  };
  for (std::uint8_t b : bytes) {
    for (MavlinkEvent e = d.feed(b); e != MavlinkEvent::none; e = d.next()) take(e);
  }
  if (flush) {
    for (MavlinkEvent e = d.flush(); e != MavlinkEvent::none; e = d.flush()) take(e);
  }
  return out;
}

inline std::vector<Event> frames_of(const std::vector<Event>& events) {
  std::vector<Event> f;
  for (const Event& e : events) {
    if (e.kind == MavlinkEvent::frame) f.push_back(e);
  }
  return f;
}

template <class M>
std::vector<std::uint8_t> frame_bytes(const M& m, FrameHeader h = {}, Signer* signer = nullptr) {
  std::vector<std::uint8_t> out(kMaxFrameBytes);
  out.resize(encode(m, h, out.data(), out.size(), signer));
  return out;
}

inline void append(std::vector<std::uint8_t>& to, const std::vector<std::uint8_t>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

template <std::size_t N>
std::array<char, N> text(const char* s) {
  std::array<char, N> a{};
  std::strncpy(a.data(), s, N);
  return a;
}

// Rewrites a v2 frame's CRC after the caller changed its bytes (as an
// attacker who knows the message's CRC_EXTRA would).
inline void fix_crc(std::vector<std::uint8_t>& f, std::uint8_t crc_extra) {
  const std::size_t len = f[1];
  std::uint16_t crc = crc_x25(f.data() + 1, kHeaderV2 - 1 + len);
  crc = crc_x25(&crc_extra, 1, crc);
  f[kHeaderV2 + len] = static_cast<std::uint8_t>(crc & 0xFFu);
  f[kHeaderV2 + len + 1] = static_cast<std::uint8_t>(crc >> 8);
}

}  // namespace mavlink_test
