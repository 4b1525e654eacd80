#include "estimation/loop/estimator_log.hpp"
#include "hal/kit/result.hpp"

#include <catch2/catch.hpp>
#include <memory>
#include <vector>

using namespace estimation::loop;
namespace ef = estimation::fusion;

namespace {

std::vector<std::uint8_t> log_of(const std::vector<Record>& records) {
  std::vector<std::uint8_t> out(std::begin(kLogMagic), std::end(kLogMagic));
  std::vector<std::uint8_t> buf(kMaxRecordBytes);
  for (const Record& r : records) {
    const std::size_t n = encode(r, buf);
    out.insert(out.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return out;
}

std::vector<Record> every_kind() {
  std::vector<Record> v;
  v.push_back(InitialiseRecord{1, {1, 2, 3}, 0.5, {0.1, 0.2, 0.3}});
  v.push_back(ef::AttitudeInput{2, 0.01, -0.02, 3.0});
  ef::ImuInput imu;
  imu.t = 3;
  imu.gyro = {0.1, -0.2, 0.3};
  imu.accel = {0.0, 0.1, 9.81};
  v.push_back(imu);
  v.push_back(BaroRecord{{4, 101.5, true, 0}});
  v.push_back(RangefinderRecord{{5, 1.25, false, 3}});
  ef::OdometryInput laser;
  laser.t = 6;
  laser.t_prev = 5;
  laser.valid = false;
  laser.restart = true;
  laser.chain_start = true;
  laser.detail = 2;
  laser.dx = std::numeric_limits<double>::quiet_NaN();
  laser.covariance << 9, 8, 7, 6, 5, 4, 3, 2, 1;
  v.push_back(LaserRecord{laser});
  v.push_back(MirrorHeightRecord{{6, 1.5, false, 4}});
  ef::OdometryInput odo;
  odo.t = 7;
  odo.t_prev = 6;
  odo.valid = true;
  odo.restart = false;
  odo.chain_start = true;
  odo.detail = 0;
  odo.dx = 0.01;
  odo.dy = -0.02;
  odo.dyaw = 0.003;
  odo.covariance << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  v.push_back(odo);
  v.push_back(ef::TrackerInput{8, {4, 5, 6}, 0.005});
  v.push_back(StepRecord{9});
  EstimateRecord e;
  e.t = 10;
  e.position = {1, 1, 1};
  e.reset_count = 4;
  e.position_valid = true;
  v.push_back(e);
  return v;
}

}  // namespace

TEST_CASE("every record kind survives encoding and decoding unchanged", "[loop][log]") {
  const std::vector<Record> in = every_kind();
  const std::vector<std::uint8_t> bytes = log_of(in);
  LogReader reader(bytes);
  CHECK(reader.has_magic());
  auto out = std::make_unique<Record>();
  std::size_t i = 0;
  while (reader.next(*out)) {
    REQUIRE(i < in.size());
    REQUIRE(out->index() == in[i].index());
    // Byte-identical re-encoding is the strictest comparison (NaN included).
    std::vector<std::uint8_t> a(kMaxRecordBytes), b(kMaxRecordBytes);
    const std::size_t na = encode(in[i], a), nb = encode(*out, b);
    REQUIRE(na == nb);
    REQUIRE(std::equal(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(na), b.begin()));
    ++i;
  }
  CHECK(i == in.size());
  CHECK(reader.records() == in.size());
  CHECK(reader.skipped_bytes() == 0);
  CHECK(std::get<LaserRecord>(in[5]).in.restart);
  CHECK(std::holds_alternative<MirrorHeightRecord>(in[6]));
}

TEST_CASE("a damaged record is counted and skipped, and the records after it are read", "[loop][log]") {
  std::vector<std::uint8_t> bytes = log_of(every_kind());
  // Flip a byte inside the attitude record's payload (after magic 8, init record 3+64+2).
  const std::size_t attitude_payload = 8 + (3 + 64 + 2) + 3 + 4;
  bytes[attitude_payload] ^= 0x40;
  LogReader reader(bytes);
  auto r = std::make_unique<Record>();
  std::vector<std::size_t> kinds;
  while (reader.next(*r)) kinds.push_back(r->index());
  CHECK(reader.errors(DecodeError::bad_checksum) >= 1);
  CHECK(hal::kit::codec_error(DecodeError::bad_checksum, "estimator log").view() == "estimator log: bad_checksum");
  CHECK(kinds.size() == every_kind().size() - 1);
  CHECK(kinds.front() == 0);  // the initialise record
  CHECK(kinds[1] == 2);       // the attitude record is gone; the IMU follows
  CHECK(kinds.back() == 9);   // ... and everything to the end is there
}

TEST_CASE("a log cut short ends at its last whole record and says so", "[loop][log]") {
  std::vector<std::uint8_t> bytes = log_of(every_kind());
  REQUIRE(bytes.size() > 10);
  bytes.erase(bytes.end() - 10, bytes.end());  // inside the last (estimate) record
  LogReader reader(bytes);
  auto r = std::make_unique<Record>();
  int n = 0;
  while (reader.next(*r)) ++n;
  CHECK(n == static_cast<int>(every_kind().size()) - 1);
  CHECK(reader.errors(DecodeError::truncated) == 1);
}

TEST_CASE("garbage is rejected with a reason, never read as records", "[loop][log]") {
  std::vector<std::uint8_t> junk(4096);
  for (std::size_t i = 0; i < junk.size(); ++i) junk[i] = static_cast<std::uint8_t>((i * 7919u) >> 3);
  LogReader reader(junk);
  CHECK_FALSE(reader.has_magic());
  auto r = std::make_unique<Record>();
  int n = 0;
  while (reader.next(*r)) ++n;
  CHECK(n == 0);
  std::uint64_t errors = 0;
  for (int e = 1; e < kDecodeErrors; ++e) errors += reader.errors(static_cast<DecodeError>(e));
  CHECK(errors > 0);
  CHECK(reader.skipped_bytes() == junk.size());
}

TEST_CASE("a record whose length does not fit its kind is refused", "[loop][log]") {
  std::vector<std::uint8_t> buf(kMaxRecordBytes);
  const std::size_t n = encode(StepRecord{42}, buf);
  REQUIRE(n == 3 + 8 + 2);
  buf[1] = 9;  // claims 9 payload bytes for an 8-byte kind
  auto r = std::make_unique<Record>();
  std::size_t used = 0;
  CHECK(LogReader::decode(std::span<const std::uint8_t>(buf.data(), n + 1), *r, used) == DecodeError::bad_length);
  buf[0] = 200;
  CHECK(LogReader::decode(std::span<const std::uint8_t>(buf.data(), n), *r, used) == DecodeError::unknown_kind);
}

TEST_CASE("a height record whose valid byte is neither 0 nor 1 is refused, as it would not re-encode to itself",
          "[loop][log]") {
  std::vector<std::uint8_t> buf(kMaxRecordBytes);
  const std::size_t n = encode(BaroRecord{{4, 1.5, true, 0}}, buf);
  const std::size_t valid_byte = 3 + 8 + 8;  // after kind, length, t and height
  REQUIRE(buf[valid_byte] == 1);
  buf[valid_byte] = 5;
  // Fix the checksum so that only the value is wrong.
  std::uint32_t a = 0, b = 0;
  for (std::size_t i = 3; i < n - 2; ++i) {
    a = (a + buf[i]) % 255;
    b = (b + a) % 255;
  }
  buf[n - 2] = static_cast<std::uint8_t>(a);
  buf[n - 1] = static_cast<std::uint8_t>(b);
  auto r = std::make_unique<Record>();
  std::size_t used = 0;
  CHECK(LogReader::decode(std::span<const std::uint8_t>(buf.data(), n), *r, used) == DecodeError::bad_value);
}
