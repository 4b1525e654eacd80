// libFuzzer target for the MAVLink codec: the decoder (with and without a
// key) on arbitrary bytes, the invariants of what it returns, and its
// resynchronisation: a good frame after any bytes is never lost.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "drivers/mavlink/mavlink_messages.hpp"

using namespace drivers::mavlink;

namespace {

struct Outcome {
  std::vector<std::uint32_t> events;  // kind, error, msgid
  std::uint64_t frames = 0;
};

Outcome run(MavlinkDecoder& d, const std::uint8_t* data, std::size_t size, bool drain_always) {
  Outcome o;
  auto take = [&](MavlinkEvent e) {
    o.events.push_back(static_cast<std::uint32_t>(e));
    o.events.push_back(static_cast<std::uint32_t>(d.last_error()));
    if (e == MavlinkEvent::frame || e == MavlinkEvent::rejected) {
      const Frame& f = d.frame();
      o.events.push_back(f.msgid);
      const MessageInfo* info = find_message(known_messages(), f.msgid);
      if (info == nullptr) __builtin_trap();                 // only known messages come out
      if (f.length > info->max_length) __builtin_trap();
      for (std::size_t i = f.length; i < f.payload.size(); ++i) {
        if (f.payload[i] != 0) __builtin_trap();             // zero-extended
      }
      if (f.version == 1 && (f.is_signed || f.length < info->min_length)) __builtin_trap();
      if ((f.incompat_flags & ~kKnownIncompatFlags) != 0) __builtin_trap();
      if (e == MavlinkEvent::frame) {
        ++o.frames;
        // A frame re-encoded by us decodes again to the same payload.
        std::array<std::uint8_t, kMaxFrameBytes> again{};
        FrameHeader h;
        h.seq = f.seq;
        h.system_id = f.system_id;
        h.component_id = f.component_id;
        const std::size_t n = encode_frame(h, f.msgid, info->crc_extra, f.payload.data(), info->max_length, again.data(),
                                           again.size());
        if (n == 0) __builtin_trap();
        MavlinkDecoder d2;
        bool found = false;
        for (std::size_t i = 0; i < n; ++i) {
          for (MavlinkEvent e2 = d2.feed(again[i]); e2 != MavlinkEvent::none; e2 = d2.next()) {
            if (e2 != MavlinkEvent::frame || d2.frame().payload != f.payload) __builtin_trap();
            found = true;
          }
        }
        if (!found) __builtin_trap();
      }
    }
  };
  for (std::size_t i = 0; i < size; ++i) {
    const MavlinkEvent e = d.feed(data[i]);
    if (e != MavlinkEvent::none) take(e);
    if (drain_always || (data[i] & 1u) != 0) {
      for (MavlinkEvent n = d.next(); n != MavlinkEvent::none; n = d.next()) take(n);
    }
    if (d.pending() > kMaxFrameBytes) __builtin_trap();
  }
  for (MavlinkEvent n = d.flush(); n != MavlinkEvent::none; n = d.flush()) take(n);
  if (d.pending() != 0) __builtin_trap();
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // 1. Arbitrary bytes, with and without a key; a lazy caller (next() not
  //    always drained) sees the same events in the same order.
  SigningKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(i * 7 + 1);
  {
    MavlinkDecoder eager, lazy;
    const Outcome a = run(eager, data, size, true);
    const Outcome b = run(lazy, data, size, false);
    if (a.events != b.events || a.frames != eager.frames()) __builtin_trap();
    MavlinkDecoder keyed;
    keyed.set_signing_key(key);
    keyed.set_time(size > 8 ? static_cast<std::uint64_t>(data[0]) << 40 : 0);
    run(keyed, data, size, true);
  }
  // 2. Whatever comes before it (here: the input without STX bytes 0xFD/0xFE
  //    in its last 280 bytes, so that no frame in progress can still be
  //    waiting), a good signed frame is decoded and verified.
  {
    std::vector<std::uint8_t> stream(data, data + size);
    for (std::size_t i = stream.size() > kMaxFrameBytes ? stream.size() - kMaxFrameBytes : 0; i < stream.size(); ++i) {
      if (stream[i] == kStxV1 || stream[i] == kStxV2) stream[i] = 0;
    }
    Heartbeat hb;
    hb.type = 2;
    hb.custom_mode = size;
    Signer s;
    s.key = key;
    s.link_id = 1;
    s.timestamp = kTimestampMask - 1;  // newer than any stream the input can have opened
    std::array<std::uint8_t, kMaxFrameBytes> good{};
    const std::size_t n = encode(hb, FrameHeader{0, 77, 1, 0}, good.data(), good.size(), &s);
    stream.insert(stream.end(), good.begin(), good.begin() + static_cast<long>(n));
    MavlinkDecoder d;
    d.set_signing_key(key);
    bool found = false;
    for (std::size_t i = 0; i < stream.size(); ++i) {
      for (MavlinkEvent e = d.feed(stream[i]); e != MavlinkEvent::none; e = d.next()) {
        if (e == MavlinkEvent::frame && i + 1 == stream.size() && d.frame().auth == Auth::verified &&
            d.frame().system_id == 77) {
          found = true;
        }
      }
    }
    if (!found) __builtin_trap();
  }
  // 3. Unpacking any payload into any message is safe.
  {
    std::array<std::uint8_t, kMaxPayload> p{};
    std::memcpy(p.data(), data, size < p.size() ? size : p.size());
    for_each_message_type([&](auto m) { unpack(p.data(), m); });
  }
  return 0;
}
