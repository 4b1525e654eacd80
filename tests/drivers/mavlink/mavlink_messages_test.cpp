// Every message: its table entry, its wire size, and a round trip through
// a v2 frame (unsigned and signed) with every field set to its own value.
#include <catch2/catch.hpp>

#include <set>
#include <string>
#include <type_traits>

#include "tests/drivers/mavlink/mavlink_test_support.hpp"

using namespace mavlink_test;

namespace {

// Gives every field (and array element) its own value from a counter, no byte zero.
struct Filler {
  std::uint32_t n = 1;
  template <class T>
  void set(T& v) {
    ++n;
    if constexpr (std::is_floating_point_v<T>) {
      v = static_cast<T>(n) * static_cast<T>(0.75);
    } else {
      // every byte non-zero (so nothing is trimmed), distinct per field
      v = static_cast<T>(0x0101010101010101ull * (n % 254u + 1u));
    }
  }
  template <class T>
  void operator()(T& v) {
    set(v);
  }
  template <class T, std::size_t N>
  void operator()(std::array<T, N>& a) {
    for (T& v : a) set(v);
  }
};

// Counts the bytes pack() must write.
struct Sizer {
  std::size_t bytes = 0;
  template <class T>
  void operator()(const T&) {
    bytes += sizeof(T);
  }
  template <class T, std::size_t N>
  void operator()(const std::array<T, N>&) {
    bytes += sizeof(T) * N;
  }
};

template <class M>
M filled() {
  M m;
  Filler f;
  M::fields(m, f);
  return m;
}

}  // namespace

TEST_CASE("the message table lists every message once, sorted by id, as its struct declares it") {
  std::set<std::uint32_t> ids;
  std::size_t count = 0;
  for_each_message_type([&](auto m) {
    using M = decltype(m);
    ++count;
    ids.insert(M::kId);
    const MessageInfo* info = find_message(known_messages(), M::kId);
    REQUIRE(info != nullptr);
    CHECK(info->crc_extra == M::kCrcExtra);
    CHECK(info->min_length == M::kMinLength);
    CHECK(info->max_length == M::kMaxLength);
    CHECK(std::string(info->name) == M::kName);
    Sizer s;
    M::fields(m, s);
    CHECK(s.bytes == M::kMaxLength);  // fields() lists every byte of the payload
    CHECK(M::kMinLength <= M::kMaxLength);
  });
  CHECK(count == 30);
  CHECK(ids.size() == 30);
  CHECK(known_messages().size() == 30);
  CHECK(find_message(known_messages(), 2) == nullptr);
  CHECK(find_message(known_messages(), 0)->id == 0);
  CHECK(find_message(known_messages(), 263)->id == 263);
}

TEST_CASE("every message survives a round trip through a v2 frame, unsigned and signed") {
  for_each_message_type([](auto proto) {
    using M = decltype(proto);
    INFO(M::kName);
    const M m = filled<M>();
    CHECK_FALSE(m == M{});
    FrameHeader h;
    h.seq = 17;
    h.system_id = 1;
    h.component_id = 191;
    const auto plain = frame_bytes(m, h);
    REQUIRE(plain.size() == frame_capacity(M::kMaxLength, false));
    Signer s;
    s.key.fill(0x5A);
    s.timestamp = 1000;
    const auto signed_bytes = frame_bytes(m, h, &s);
    REQUIRE(signed_bytes.size() == frame_capacity(M::kMaxLength, true));

    MavlinkDecoder d;
    d.set_signing_key(s.key);
    std::vector<std::uint8_t> stream = plain;
    append(stream, signed_bytes);
    const auto ev = decode_all(d, stream);
    REQUIRE(ev.size() == 2);
    for (const Event& e : ev) {
      REQUIRE(e.kind == MavlinkEvent::frame);
      CHECK(e.frame.msgid == M::kId);
      CHECK(e.frame.seq == 17);
      CHECK(e.frame.component_id == 191);
      M out;
      REQUIRE(decode(e.frame, out));
      CHECK(out == m);
    }
    CHECK(ev[0].frame.auth == Auth::not_signed);
    CHECK(ev[1].frame.auth == Auth::verified);

    // Only extension fields zero: the frame still carries every base field.
    M base = m;
    M::fields(base, [n = std::size_t{0}](auto& field) mutable {
      n += sizeof(field);
      if (n > M::kMinLength) field = {};
    });
    MavlinkDecoder d2;
    const auto g = frames_of(decode_all(d2, frame_bytes(base, h)));
    REQUIRE(g.size() == 1);
    CHECK(g[0].frame.length <= M::kMinLength);
    M out2;
    REQUIRE(decode(g[0].frame, out2));
    CHECK(out2 == base);
  });
}
