// Writes fuzz seeds for fuzz_mavlink_codec from our encoder and the golden
// frames of c_library_v2:
//   make_mavlink_corpus <dir>
// Signed seeds use the fuzz target's key (byte i = 7 i + 1).
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/mavlink/mavlink_messages.hpp"
#include "tests/drivers/mavlink/golden_frames.hpp"

using namespace drivers::mavlink;

namespace {
using Bytes = std::vector<std::uint8_t>;

template <class M>
void add(Bytes& to, const M& m, std::uint8_t seq, Signer* s = nullptr) {
  std::array<std::uint8_t, kMaxFrameBytes> f{};
  FrameHeader h;
  h.seq = seq;
  h.system_id = 1;
  h.component_id = 1;
  const std::size_t n = encode(m, h, f.data(), f.size(), s);
  to.insert(to.end(), f.begin(), f.begin() + static_cast<long>(n));
}
template <std::size_t N>
void add(Bytes& to, const std::uint8_t (&a)[N]) {
  to.insert(to.end(), a, a + N);
}
bool write(const std::string& dir, const char* name, const Bytes& b) {
  std::ofstream out(dir + "/" + name, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  return static_cast<bool>(out);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_mavlink_corpus <dir>\n");
    return 2;
  }
  const std::string dir = argv[1];
  Signer s;
  for (std::size_t i = 0; i < s.key.size(); ++i) s.key[i] = static_cast<std::uint8_t>(i * 7 + 1);
  s.link_id = 2;
  s.timestamp = 37876543210000ull;

  Bytes every, every_signed, golden, mixed, cut, replay;
  std::uint8_t seq = 0;
  for_each_message_type([&](auto m) {
    decltype(m)::fields(m, [&](auto& f) {
      using F = std::decay_t<decltype(f)>;
      if constexpr (std::is_arithmetic_v<F>) f = static_cast<F>(seq + 3);
    });
    add(every, m, seq);
    add(every_signed, m, seq, &s);
    ++seq;
  });
  add(golden, mavlink_golden::kHeartbeatV2);
  add(golden, mavlink_golden::kAttitudeV1);
  add(golden, mavlink_golden::kStatustextV2);
  add(golden, mavlink_golden::kMissionItemIntSigned);
  add(golden, mavlink_golden::kParamValueSigned);

  Heartbeat hb;
  hb.type = 2;
  Attitude at;
  at.roll = 0.5f;
  mixed = {0x00, 0xFD, 0x13, 0xFE, 0x55};
  add(mixed, hb, 1);
  mixed.push_back(0xFD);
  add(mixed, at, 2);
  Bytes bad;
  add(bad, at, 3);
  bad[14] ^= 0x20;  // bad CRC
  mixed.insert(mixed.end(), bad.begin(), bad.end());
  add(mixed, hb, 4, &s);

  Bytes whole;
  add(whole, at, 5);
  cut.assign(whole.begin(), whole.begin() + 17);  // cut, then a good frame
  add(cut, hb, 6);

  Bytes once;
  add(once, hb, 7, &s);
  replay = once;
  replay.insert(replay.end(), once.begin(), once.end());  // the same signed frame twice

  bool ok = write(dir, "every_message", every) && write(dir, "every_message_signed", every_signed) &&
            write(dir, "golden", golden) && write(dir, "garbage_and_bad_crc", mixed) && write(dir, "cut_frame", cut) &&
            write(dir, "replay", replay);
  if (!ok) {
    std::fprintf(stderr, "make_mavlink_corpus: cannot write to %s\n", dir.c_str());
    return 1;
  }
  return 0;
}
