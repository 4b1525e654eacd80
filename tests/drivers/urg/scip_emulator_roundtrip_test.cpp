// The codec against the emulator's bytes: two independent readings of SCIP 2.0.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "drivers/urg/scip_codec.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"

using namespace drivers::urg;

namespace {
std::uint16_t value_of(std::uint64_t k, std::size_t s) { return static_cast<std::uint16_t>((s * 37 + k * 11) % 5700); }

struct Link {
  hal::sim::UrgEmulator emu{{}, [](std::uint64_t k, std::uint16_t* v, std::size_t n) {
                              for (std::size_t s = 0; s < n; ++s) v[s] = value_of(k, s);
                            }};
  hal::posix::PosixSerialPort port;
  ScipDecoder dec;
  Link() {
    REQUIRE(emu.start() == 0);
    REQUIRE(port.open(emu.path().c_str(), 115200).ok());
  }
  void send(const std::string& body) {
    char buf[64];
    const std::size_t n = scip_encode_command(body, buf, sizeof buf);
    REQUIRE(port.write_all(reinterpret_cast<const std::uint8_t*>(buf), n, hal::kNsPerS).ok());
    dec.expect_echo(body);
  }
  // The next reply (or fails after 2 s).
  const ScipReply& next() {
    for (int i = 0; i < 200; ++i) {
      std::uint8_t b[256];
      const auto r = port.read(b, sizeof b, 10 * hal::kNsPerMs);
      for (std::size_t j = 0; j < r.bytes; ++j) {
        REQUIRE(dec.feed(b[j]) != ScipEvent::error);
        if (dec.reply().data_len == 0 && false) break;
      }
      if (dec.replies() > seen_) {
        ++seen_;
        return dec.reply();
      }
    }
    FAIL("no reply");
    return dec.reply();
  }
  std::uint64_t seen_ = 0;
};
}  // namespace

TEST_CASE("the emulator's info replies decode with the URG-04LX-UG01 parameters") {
  Link l;
  l.send("VV");
  const ScipReply& vv = l.next();
  CHECK(vv.status_view() == "00");
  CHECK(vv.info("PROT") == "SCIP 2.0");
  l.send("PP");
  const ScipReply& pp = l.next();
  CHECK(pp.info("MODL") == "URG-04LX-UG01(Simple-URG)(Hokuyo Automatic Co.,Ltd.)");
  CHECK(pp.info("AMIN") == "44");
  CHECK(pp.info("AMAX") == "725");
  CHECK(pp.info("AFRT") == "384");
  CHECK(pp.info("ARES") == "1024");
  CHECK(pp.info("DMIN") == "20");
  CHECK(pp.info("DMAX") == "5600");
  l.send("SCIP2.0");
  CHECK(l.next().status_view() == "0E");
}

TEST_CASE("continuous MD scans round-trip through the emulator value for value") {
  Link l;
  l.send("MD0000076801003");  // 3 scans of all 769 steps
  CHECK(l.next().status_view() == "00");
  std::vector<std::uint32_t> v(800);
  for (int k = 0; k < 3; ++k) {
    l.dec.expect_echo("");
    const ScipReply& r = l.next();
    CHECK(r.status_number() == 99);
    CHECK(r.echo_view() == "MD00000768010" + std::string(1, '0') + std::to_string(2 - k));
    REQUIRE(r.has_timestamp);
    REQUIRE(scip_decode_values(r.data_view(), 3, v.data(), v.size()) == 769);
    for (std::size_t s = 0; s < 769; ++s) REQUIRE(v[s] == value_of(static_cast<std::uint64_t>(k), s));
  }
  CHECK_FALSE(l.emu.streaming());  // the 3 scans are done
}

TEST_CASE("MS scans with a cluster round-trip with 2-char values") {
  Link l;
  l.send("MS0100019902000");
  CHECK(l.next().status_view() == "00");
  l.dec.expect_echo("MS0100019902000");
  const ScipReply& r = l.next();
  std::vector<std::uint32_t> v(64);
  REQUIRE(scip_decode_values(r.data_view(), 2, v.data(), v.size()) == 50);
  for (std::size_t i = 0; i < 50; ++i) {
    const std::size_t s = 100 + 2 * i;
    std::uint32_t want = value_of(0, s);
    const std::uint32_t other = value_of(0, s + 1);
    if (other >= 20 && (want < 20 || other < want)) want = other;
    if (want > 4095) want = 4095;
    CHECK(v[i] == want);
  }
  l.send("QT");
  // Scans that were on their way may come first; QT's reply follows.
  for (int i = 0; i < 5 && l.next().symbol() != "QT"; ++i) {
  }
  CHECK(l.dec.reply().status_view() == "00");
}
