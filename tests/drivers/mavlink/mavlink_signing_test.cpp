// MAVLink message signing: the signature, the timestamps, the link id and the
// replay window per (system, component, link) stream.
#include <catch2/catch.hpp>

#include "tests/drivers/mavlink/mavlink_test_support.hpp"

using namespace mavlink_test;

namespace {
SigningKey key(std::uint8_t base) {
  SigningKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(base + i);
  return k;
}
Signer signer(std::uint8_t link, std::uint64_t ts, std::uint8_t key_base = 0x10) {
  Signer s;
  s.key = key(key_base);
  s.link_id = link;
  s.timestamp = ts;
  return s;
}
CommandLong arm() {
  CommandLong c;
  c.target_system = 1;
  c.target_component = 1;
  c.command = 400;
  c.param1 = 1.0f;
  return c;
}
FrameHeader from(std::uint8_t sys, std::uint8_t comp) {
  FrameHeader h;
  h.system_id = sys;
  h.component_id = comp;
  return h;
}
constexpr std::uint64_t kT = 37876543210000ull;
}  // namespace

TEST_CASE("signing timestamps count 10 us since 2015-01-01") {
  const std::int64_t epoch_ns = 1420070400LL * 1000000000LL;
  CHECK(signing_timestamp_from_unix_ns(epoch_ns) == 0);
  CHECK(signing_timestamp_from_unix_ns(epoch_ns + 1000000000LL) == 100000);
  CHECK(signing_timestamp_from_unix_ns(epoch_ns + 25000) == 2);
  CHECK(signing_timestamp_from_unix_ns(0) == 0);  // before the epoch
}

TEST_CASE("a signed frame carries link id and timestamp and verifies with the key") {
  Signer s = signer(3, kT);
  const auto f = frame_bytes(arm(), from(255, 190), &s);
  CHECK(f.size() == kHeaderV2 + f[1] + kCrcSize + kSignatureBlockSize);
  CHECK(f[2] == kIncompatSigned);
  CHECK(s.timestamp == kT + 1);  // the next frame's is later
  MavlinkDecoder d;
  d.set_signing_key(key(0x10));
  const auto ev = decode_all(d, f);
  REQUIRE(ev.size() == 1);
  REQUIRE(ev[0].kind == MavlinkEvent::frame);
  CHECK(ev[0].frame.is_signed);
  CHECK(ev[0].frame.auth == Auth::verified);
  CHECK(ev[0].frame.link_id == 3);
  CHECK(ev[0].frame.timestamp == kT);
  CHECK(d.local_time() == kT);
  CommandLong out;
  REQUIRE(decode(ev[0].frame, out));
  CHECK(out == arm());
}

TEST_CASE("a signed frame without a key is delivered as not checked, and an unsigned one with a key as unsigned") {
  Signer s = signer(0, kT);
  MavlinkDecoder no_key;
  const auto a = decode_all(no_key, frame_bytes(arm(), from(255, 190), &s));
  REQUIRE(a.size() == 1);
  CHECK(a[0].kind == MavlinkEvent::frame);
  CHECK(a[0].frame.auth == Auth::not_checked);
  MavlinkDecoder keyed;
  keyed.set_signing_key(key(0x10));
  const auto b = decode_all(keyed, frame_bytes(arm(), from(255, 190)));
  REQUIRE(b.size() == 1);
  CHECK(b[0].kind == MavlinkEvent::frame);
  CHECK(b[0].frame.auth == Auth::not_signed);
}

TEST_CASE("a frame signed with another key, or altered after signing, is rejected as a bad signature") {
  MavlinkDecoder d;
  d.set_signing_key(key(0x10));
  Signer wrong = signer(0, kT, 0x11);
  const auto a = decode_all(d, frame_bytes(arm(), from(255, 190), &wrong));
  REQUIRE(a.size() == 1);
  CHECK(a[0].kind == MavlinkEvent::rejected);
  CHECK(a[0].error == MavlinkError::bad_signature);
  CHECK(a[0].frame.auth == Auth::bad_signature);

  // The attacker changes the command and mends the CRC; the signature no longer fits.
  Signer s = signer(0, kT + 10);
  auto f = frame_bytes(arm(), from(255, 190), &s);
  f[kHeaderV2 + 28] = 0x91;  // command 400 -> 401
  fix_crc(f, CommandLong::kCrcExtra);
  const auto b = decode_all(d, f);
  REQUIRE(b.size() == 1);
  CHECK(b[0].kind == MavlinkEvent::rejected);
  CHECK(b[0].error == MavlinkError::bad_signature);

  // A changed timestamp (a replay dressed up as new) breaks it too.
  auto g = frame_bytes(arm(), from(255, 190), &s);
  g[g.size() - 12] ^= 0x01;
  const auto c = decode_all(d, g);
  REQUIRE(c.size() == 1);
  CHECK(c[0].error == MavlinkError::bad_signature);
  CHECK(d.errors(MavlinkError::bad_signature) == 3);
  CHECK(d.rejected() == 3);
  CHECK(d.frames() == 0);
  CHECK(d.local_time() == 0);  // rejected frames move no clock
}

TEST_CASE("a replayed frame, or an older one on the same stream, is rejected and counted") {
  MavlinkDecoder d;
  d.set_signing_key(key(0x10));
  Signer s = signer(1, kT);
  const auto first = frame_bytes(arm(), from(255, 190), &s);
  const auto second = frame_bytes(arm(), from(255, 190), &s);
  REQUIRE(decode_all(d, second)[0].kind == MavlinkEvent::frame);
  const auto replay = decode_all(d, second);
  REQUIRE(replay.size() == 1);
  CHECK(replay[0].kind == MavlinkEvent::rejected);
  CHECK(replay[0].error == MavlinkError::replayed_timestamp);
  const auto older = decode_all(d, first);
  CHECK(older[0].error == MavlinkError::replayed_timestamp);
  CHECK(d.errors(MavlinkError::replayed_timestamp) == 2);

  SECTION("streams are kept apart by system, component and link") {
    Signer other_link = signer(2, kT);
    CHECK(decode_all(d, frame_bytes(arm(), from(255, 190), &other_link))[0].kind == MavlinkEvent::frame);
    Signer same_link = signer(1, kT);
    CHECK(decode_all(d, frame_bytes(arm(), from(254, 190), &same_link))[0].kind == MavlinkEvent::frame);
    CHECK(decode_all(d, frame_bytes(arm(), from(255, 191), &same_link))[0].kind == MavlinkEvent::frame);
    Signer again = signer(1, kT + 1);  // the first stream's last timestamp
    CHECK(decode_all(d, frame_bytes(arm(), from(255, 190), &again))[0].error == MavlinkError::replayed_timestamp);
  }
  SECTION("a forged frame with a far-future timestamp does not lock the stream") {
    Signer forger = signer(1, kT + 1000000, 0x77);
    CHECK(decode_all(d, frame_bytes(arm(), from(255, 190), &forger))[0].error == MavlinkError::bad_signature);
    Signer next = signer(1, kT + 5);
    CHECK(decode_all(d, frame_bytes(arm(), from(255, 190), &next))[0].kind == MavlinkEvent::frame);
  }
  SECTION("reset_streams() forgets the windows") {
    d.reset_streams();
    CHECK(decode_all(d, second)[0].kind == MavlinkEvent::frame);
  }
}

TEST_CASE("a new stream whose timestamp is more than a minute behind the local time is stale") {
  MavlinkDecoder d;
  d.set_signing_key(key(0x10));
  d.set_time(kT);
  Signer old = signer(0, kT - MavlinkDecoder::kStaleWindow - 1);
  const auto a = decode_all(d, frame_bytes(arm(), from(255, 190), &old));
  REQUIRE(a.size() == 1);
  CHECK(a[0].kind == MavlinkEvent::rejected);
  CHECK(a[0].error == MavlinkError::stale_timestamp);
  CHECK(d.errors(MavlinkError::stale_timestamp) == 1);
  Signer recent = signer(0, kT - MavlinkDecoder::kStaleWindow + 1);
  CHECK(decode_all(d, frame_bytes(arm(), from(255, 190), &recent))[0].kind == MavlinkEvent::frame);
  // The local time follows the newest verified timestamp, never goes back.
  d.set_time(1);
  CHECK(d.local_time() == kT);
  Signer ahead = signer(5, kT + 9000000);
  CHECK(decode_all(d, frame_bytes(arm(), from(255, 190), &ahead))[0].kind == MavlinkEvent::frame);
  CHECK(d.local_time() == kT + 9000000);
  Signer now_stale = signer(6, kT);  // fine a moment ago, more than a minute behind now
  CHECK(decode_all(d, frame_bytes(arm(), from(255, 190), &now_stale))[0].error == MavlinkError::stale_timestamp);
}

TEST_CASE("a new stream beyond the fixed stream table is rejected and counted") {
  MavlinkDecoder d;
  d.set_signing_key(key(0x10));
  for (std::size_t i = 0; i < MavlinkDecoder::kMaxStreams; ++i) {
    Signer s = signer(static_cast<std::uint8_t>(i), kT);
    REQUIRE(decode_all(d, frame_bytes(arm(), from(255, 190), &s))[0].kind == MavlinkEvent::frame);
  }
  Signer extra = signer(200, kT);
  const auto a = decode_all(d, frame_bytes(arm(), from(255, 190), &extra));
  CHECK(a[0].kind == MavlinkEvent::rejected);
  CHECK(a[0].error == MavlinkError::stream_table_full);
  Signer known = signer(0, kT + 1);  // known streams go on
  CHECK(decode_all(d, frame_bytes(arm(), from(255, 190), &known))[0].kind == MavlinkEvent::frame);
}

TEST_CASE("a signer's timestamps strictly increase and follow the clock") {
  Signer s = signer(0, 100);
  frame_bytes(arm(), {}, &s);
  frame_bytes(arm(), {}, &s);
  CHECK(s.timestamp == 102);
  s.advance_to(50);  // never back
  CHECK(s.timestamp == 102);
  s.advance_to(5000);
  const auto f = frame_bytes(arm(), {}, &s);
  MavlinkDecoder d;
  const auto ev = decode_all(d, f);
  CHECK(ev[0].frame.timestamp == 5000);
}

TEST_CASE("a bad signature inside a stream costs only its frame") {
  MavlinkDecoder d;
  d.set_signing_key(key(0x10));
  Signer good = signer(0, kT);
  Signer bad = signer(0, kT, 0x99);
  std::vector<std::uint8_t> stream;
  append(stream, frame_bytes(arm(), from(255, 190), &good));
  append(stream, frame_bytes(arm(), from(255, 190), &bad));
  append(stream, frame_bytes(arm(), from(255, 190), &good));
  const auto ev = decode_all(d, stream);
  REQUIRE(ev.size() == 3);
  CHECK(ev[0].kind == MavlinkEvent::frame);
  CHECK(ev[1].kind == MavlinkEvent::rejected);
  CHECK(ev[2].kind == MavlinkEvent::frame);
  CHECK(d.garbage_bytes() == 0);
}
