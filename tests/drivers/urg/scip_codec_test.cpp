#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "drivers/urg/scip_codec.hpp"

using namespace drivers::urg;

namespace {
// Feeds text; returns the events in order.
std::vector<ScipEvent> feed(ScipDecoder& d, const std::string& s, std::vector<std::string>* echoes = nullptr) {
  std::vector<ScipEvent> ev;
  for (const char c : s) {
    const ScipEvent e = d.feed(static_cast<std::uint8_t>(c));
    if (e != ScipEvent::none) ev.push_back(e);
    if (e == ScipEvent::reply && echoes != nullptr) echoes->emplace_back(d.reply().echo_view());
  }
  return ev;
}
std::string line(const std::string& body) { return body + scip_sum(body) + "\n"; }
std::string enc(std::uint32_t v, int n) {
  std::string s(static_cast<std::size_t>(n), '0');
  REQUIRE(scip_encode(v, n, s.data()));
  return s;
}
// A whole MD scan reply for steps first..last with the given values.
std::string md_reply(const std::string& echo, std::uint32_t stamp, const std::vector<std::uint32_t>& v) {
  std::string data;
  for (const std::uint32_t x : v) data += enc(x, 3);
  std::string out = echo + "\n99b\n" + line(enc(stamp, 4));
  for (std::size_t i = 0; i < data.size(); i += 64) out += line(data.substr(i, 64));
  return out + "\n";
}
}  // namespace

TEST_CASE("sum characters match the protocol's check values") {
  CHECK(scip_sum("00") == 'P');
  CHECK(scip_sum("99") == 'b');
  CHECK(scip_sum("0E") == 'e');
}

TEST_CASE("2-, 3- and 4-char encodings match the protocol's check values") {
  std::uint32_t v = 0;
  REQUIRE(scip_decode("CB", v));
  CHECK(v == 1234u);
  REQUIRE(scip_decode("1Dh", v));
  CHECK(v == 5432u);
  REQUIRE(scip_decode("m2@0", v));
  CHECK(v == 16000000u);
  CHECK(enc(1234, 2) == "CB");
  CHECK(enc(5432, 3) == "1Dh");
  CHECK(enc(16000000, 4) == "m2@0");
  char out[2];
  CHECK_FALSE(scip_encode(4096, 2, out));  // 12 bits only
  CHECK_FALSE(scip_decode("C\x7f", v));    // outside 0x30..0x6F
}

TEST_CASE("commands are encoded with their parameters and LF") {
  char buf[32];
  const std::size_t n = scip_encode_md(false, 44, 725, 1, 0, 0, buf, sizeof buf);
  CHECK(std::string(buf, n) == "MD0044072501000\n");
  const std::size_t m = scip_encode_md(true, 0, 768, 2, 1, 5, buf, sizeof buf);
  CHECK(std::string(buf, m) == "MS0000076802105\n");
  CHECK(scip_encode_md(false, 700, 44, 1, 0, 0, buf, sizeof buf) == 0u);  // end before start
  CHECK(scip_encode_command("BM", buf, 2) == 0u);                         // no room for the LF
}

TEST_CASE("an info reply is decoded with the sum that leaves out the semicolon") {
  ScipDecoder d;
  const std::string body = "DMAX:5600";
  const std::string r = "PP\n00P\n" + body + ";" + scip_sum(body) + "\nAFRT:384;" + scip_sum("AFRT:384") + "\n\n";
  const auto ev = feed(d, r);
  REQUIRE(ev == std::vector<ScipEvent>{ScipEvent::reply});
  CHECK(d.reply().symbol() == "PP");
  CHECK(d.reply().status_view() == "00");
  CHECK(d.reply().info("DMAX") == "5600");
  CHECK(d.reply().info("AFRT") == "384");
  CHECK(d.reply().info("AMIN").empty());

  // The same line with the sum taken over the ';' too is rejected.
  ScipDecoder e;
  const std::string wrong = "PP\n00P\n" + body + ";" + scip_sum(body + ";") + "\n\n";
  REQUIRE(scip_sum(body + ";") != scip_sum(body));
  CHECK(feed(e, wrong) == std::vector<ScipEvent>{ScipEvent::error});
  CHECK(e.errors(ScipError::bad_info_line) == 1u);
}

TEST_CASE("a scan reply keeps values that straddle two lines and its timestamp") {
  std::vector<std::uint32_t> values;
  for (int i = 0; i < 50; ++i) values.push_back(static_cast<std::uint32_t>(20 + i * 111));  // 150 chars: 3 lines
  values[21] = 4095 + 1234;  // straddles lines 1 and 2 (chars 63..65)
  ScipDecoder d;
  const auto ev = feed(d, md_reply("MD0044009301000", 16000000, values));
  REQUIRE(ev == std::vector<ScipEvent>{ScipEvent::reply});
  const ScipReply& r = d.reply();
  CHECK(r.status_number() == 99);
  REQUIRE(r.has_timestamp);
  CHECK(r.timestamp_ms == 16000000u);
  std::uint32_t out[64];
  REQUIRE(scip_decode_values(r.data_view(), 3, out, 64) == 50);
  for (int i = 0; i < 50; ++i) CHECK(out[i] == values[static_cast<std::size_t>(i)]);
}

TEST_CASE("a wrong status sum is rejected and counted") {
  ScipDecoder d;
  CHECK(feed(d, "BM\n00Q\n\n") == std::vector<ScipEvent>{ScipEvent::error});
  CHECK(d.errors(ScipError::bad_status_sum) == 1u);
  CHECK(d.last_error() == ScipError::bad_status_sum);
  // The next reply decodes.
  CHECK(feed(d, "BM\n02R\n\n") == std::vector<ScipEvent>{ScipEvent::reply});
  CHECK(d.reply().status_number() == 2);
}

TEST_CASE("a wrong data sum drops that reply only") {
  std::vector<std::uint32_t> v(30, 1000);
  std::string bad = md_reply("MD0044007301000", 5, v);
  const std::size_t sum_pos = bad.find('\n', bad.find('\n', bad.find('\n', bad.find('\n') + 1) + 1) + 1) - 1;
  bad[sum_pos] = static_cast<char>(bad[sum_pos] == 'Z' ? 'Y' : 'Z');
  ScipDecoder d;
  d.expect_echo("MD0044007301000");
  std::vector<std::string> echoes;
  const auto ev = feed(d, bad + md_reply("MD0044007301000", 105, v), &echoes);
  CHECK(ev == std::vector<ScipEvent>{ScipEvent::error, ScipEvent::reply});
  CHECK(d.errors(ScipError::bad_data_sum) == 1u);
  CHECK(d.reply().timestamp_ms == 105u);
  CHECK(d.last_error() == ScipError::bad_data_sum);
  CHECK(d.error().code() == hal::kit::Errc::invalid_data);
  CHECK(d.error().view() == "scip: bad data sum");
}

TEST_CASE("a status 0 from SCIP 1.1 and the 0E already-in-2.0 status are both decoded") {
  ScipDecoder d;
  CHECK(feed(d, "SCIP2.0\n0\n\n") == std::vector<ScipEvent>{ScipEvent::reply});
  CHECK(d.reply().status_view() == "0");
  CHECK(d.reply().status_number() == -1);
  CHECK(feed(d, "SCIP2.0\n0Ee\n\n") == std::vector<ScipEvent>{ScipEvent::reply});
  CHECK(d.reply().status_view() == "0E");
}

TEST_CASE("garbage glued before an expected echo costs nothing but a count") {
  std::vector<std::uint32_t> v(10, 500);
  ScipDecoder d;
  d.expect_echo("MD0044005301000");
  std::vector<std::string> echoes;
  const auto ev = feed(d, "\x01\x7f#junk" + md_reply("MD0044005301000", 7, v), &echoes);
  CHECK(ev == std::vector<ScipEvent>{ScipEvent::error, ScipEvent::reply});
  CHECK(d.errors(ScipError::garbage) == 1u);
  REQUIRE(echoes.size() == 1u);
  CHECK(echoes[0] == "MD0044005301000");
}

TEST_CASE("garbage lines are rejected and the decoder resynchronises on the next reply") {
  ScipDecoder d;
  const auto ev = feed(d, "\x01\x02zz\n\xff\xfe\n\nVV\n00P\n\n");
  REQUIRE(ev.size() == 2u);
  CHECK(ev[0] == ScipEvent::error);
  CHECK(ev[1] == ScipEvent::reply);
  CHECK(d.reply().symbol() == "VV");
  CHECK(d.errors(ScipError::garbage) == 1u);
}

TEST_CASE("a cut line followed by the next reply loses only the cut reply") {
  std::vector<std::uint32_t> v(60, 1500);
  const std::string full = md_reply("MD0044010301000", 1, v);
  const std::string cut = full.substr(0, full.size() / 2 + 3);  // inside a data line
  ScipDecoder d;
  d.expect_echo("MD0044010301000");
  std::vector<std::string> echoes;
  const auto ev = feed(d, cut + md_reply("MD0044010301000", 101, v), &echoes);
  CHECK(ev == std::vector<ScipEvent>{ScipEvent::error, ScipEvent::reply});
  CHECK(d.errors(ScipError::short_data_line) == 1u);
  CHECK(d.reply().timestamp_ms == 101u);
}

TEST_CASE("a short data line that is not the last one is a cut line") {
  // Two lines whose sums are right but the first has only 30 chars.
  ScipDecoder d;
  const std::string r = "MD0044010301000\n99b\n" + line("0001") + line(std::string(30, '0')) +
                        line(std::string(30, '1')) + "\n";
  CHECK(feed(d, r) == std::vector<ScipEvent>{ScipEvent::error});
  CHECK(d.errors(ScipError::short_data_line) == 1u);
}

TEST_CASE("an overlong line is rejected") {
  ScipDecoder d;
  const auto ev = feed(d, std::string(500, 'A') + "\n\nII\n00P\n\n");
  CHECK(ev == std::vector<ScipEvent>{ScipEvent::error, ScipEvent::reply});
  CHECK(d.errors(ScipError::line_too_long) == 1u);
}

TEST_CASE("a scan reply without a 4-char timestamp is rejected") {
  ScipDecoder d;
  CHECK(feed(d, "MD0044004401000\n99b\n" + line("012") + "\n") == std::vector<ScipEvent>{ScipEvent::error});
  CHECK(d.errors(ScipError::bad_timestamp) == 1u);
}

TEST_CASE("values decode only from whole groups of valid chars") {
  std::uint32_t out[4];
  CHECK(scip_decode_values("1Dh1Dh", 3, out, 4) == 2);
  CHECK(scip_decode_values("1Dh1D", 3, out, 4) == -1);
  CHECK(scip_decode_values("1Dh1Dh", 3, out, 1) == -1);
  CHECK(scip_decode_values("1Dh~Dh", 3, out, 4) == -1);
}

TEST_CASE("two cut replies in a row are two errors and the third reply decodes") {
  std::vector<std::uint32_t> v(682, 1500);
  const std::string echo = "MD0044072501000";
  const std::string full = md_reply(echo, 1, v);
  const std::string cut = full.substr(0, full.size() / 2 + 7);
  ScipDecoder d;
  d.expect_echo(echo);
  const auto ev = feed(d, cut + cut + md_reply(echo, 201, v));
  CHECK(ev == std::vector<ScipEvent>{ScipEvent::error, ScipEvent::error, ScipEvent::reply});
  CHECK(d.errors(ScipError::short_data_line) == 2u);
  CHECK(d.reply().timestamp_ms == 201u);
}
