// The MAVLink codec allocates nothing: encoding every message (unsigned and
// signed) and decoding a stream of good, corrupted, signed, replayed and
// garbage bytes.
#include <catch2/catch.hpp>

#include <vector>

#include "drivers/mavlink/mavlink_messages.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace drivers::mavlink;

TEST_CASE("encoding and decoding MAVLink frames allocates nothing") {
  // Everything the loop uses exists before counting starts.
  std::vector<std::uint8_t> stream(64 * 1024);
  MavlinkDecoder d;
  Signer s;
  s.key.fill(0x42);
  s.timestamp = 1000;
  d.set_signing_key(s.key);
  std::size_t frames = 0, rejected = 0, errors = 0, heartbeats = 0;

  test_support::AllocationCounter allocations;
  for (int round = 0; round < 20; ++round) {
    std::size_t n = 0;
    for_each_message_type([&](auto m) {
      decltype(m)::fields(m, [&](auto& field) { field = {}; });
      FrameHeader h;
      h.seq = static_cast<std::uint8_t>(round);
      h.system_id = 1;
      n += encode(m, h, stream.data() + n, stream.size() - n, (round & 1) != 0 ? &s : nullptr);
      stream[n++] = 0x55;  // garbage between frames
    });
    stream[n / 2] ^= 0x10;  // one frame corrupted
    for (int pass = 0; pass < 2; ++pass) {  // the second pass replays the signed frames
      for (std::size_t i = 0; i < n; ++i) {
        for (MavlinkEvent e = d.feed(stream[i]); e != MavlinkEvent::none; e = d.next()) {
          if (e == MavlinkEvent::frame) {
            ++frames;
            Heartbeat hb;
            if (decode(d.frame(), hb)) ++heartbeats;
          } else if (e == MavlinkEvent::rejected) {
            ++rejected;
          } else {
            ++errors;
          }
        }
      }
      while (d.flush() != MavlinkEvent::none) {
      }
    }
  }
  const std::size_t allocated = allocations.count();  // before Catch's own assertions allocate
  CHECK(allocated == 0);
  CHECK(frames > 20 * 30);
  CHECK(heartbeats >= 20);
  CHECK(rejected >= 10 * 28);  // replays of the signed rounds
  CHECK(errors >= 20);
  CHECK(d.errors(MavlinkError::replayed_timestamp) > 0);
}
