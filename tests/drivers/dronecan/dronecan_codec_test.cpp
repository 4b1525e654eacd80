// The DroneCAN codec against the check values of protocols.md and layouts
// worked out by hand from the DSDL definitions, and the reassembler against
// every rejection reason.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "drivers/dronecan/dronecan_codec.hpp"

using namespace drivers::dronecan;
using Outcome = TransferReassembler::Outcome;

TEST_CASE("a NodeStatus from node 10 at priority 24 has the id 0x1801550A, and the id parses back") {
  CHECK(message_can_id(24, kNodeStatusId, 10) == 0x1801550Au);
  const CanIdFields f = parse_can_id(0x1801550A);
  CHECK(f.kind == FrameKind::message);
  CHECK(f.priority == 24);
  CHECK(f.data_type_id == 341);
  CHECK(f.source_node == 10);
  CHECK(parse_can_id(0x1801558A).kind == FrameKind::service);
  CHECK(parse_can_id(0x18015500).kind == FrameKind::anonymous_message);
}

TEST_CASE("the tail byte holds start, end, toggle and the transfer id in that bit order") {
  CHECK(encode_tail({true, false, false, 3}) == 0x83);
  CHECK(encode_tail({false, false, true, 31}) == 0x3F);
  CHECK(encode_tail({false, true, false, 0}) == 0x40);
  const Tail t = decode_tail(0xB5);
  CHECK(t.start_of_transfer);
  CHECK_FALSE(t.end_of_transfer);
  CHECK(t.toggle);
  CHECK(t.transfer_id == 21);
}

TEST_CASE("CRC-16-CCITT-FALSE of \"123456789\" is the standard check value 0x29B1") {
  const char* s = "123456789";
  CHECK(crc16_ccitt_false({reinterpret_cast<const std::uint8_t*>(s), 9}) == 0x29B1);
  // Seeding with the signature equals running over its 8 little-endian bytes first.
  const std::uint8_t sig_then_payload[] = {0xF1, 0xC6, 0xA7, 0xC1, 0xD0, 0x68, 0x08, 0x0F, 0xAA};
  const std::uint8_t payload[] = {0xAA};
  CHECK(transfer_crc(kNodeStatusSignature, payload) == crc16_ccitt_false(sig_then_payload));
}

TEST_CASE("half floats: 1.5 is 0x3E00 and 5.6 is 0x459A, with rounding, subnormals and specials") {
  CHECK(float16_from_float(1.5f) == 0x3E00);
  CHECK(float16_from_float(5.6f) == 0x459A);
  CHECK(float16_from_float(-2.0f) == 0xC000);
  CHECK(float16_from_float(0.0f) == 0x0000);
  CHECK(float16_from_float(65504.0f) == 0x7BFF);
  CHECK(float16_from_float(70000.0f) == 0x7C00);
  CHECK(float16_from_float(std::numeric_limits<float>::infinity()) == 0x7C00);
  CHECK((float16_from_float(std::nanf("")) & 0x7C00) == 0x7C00);
  CHECK((float16_from_float(std::nanf("")) & 0x03FF) != 0);
  CHECK(float16_from_float(5.9604645e-8f) == 0x0001);  // the smallest subnormal
  CHECK(float16_from_float(1.0f + 1.0f / 2048) == 0x3C00);  // a tie rounds to even (down)
  CHECK(float16_from_float(1.0f + 3.0f / 2048) == 0x3C02);  // a tie rounds to even (up)
  CHECK(float16_to_float(0x3E00) == 1.5f);
  CHECK(float16_to_float(0x459A) == Approx(5.6f).margin(0.002f));
  CHECK(float16_to_float(0x0001) == 5.9604645e-8f);
  CHECK(std::isinf(float16_to_float(0xFC00)));
  CHECK(float16_to_float(0xFC00) < 0.0f);
  CHECK(std::isnan(float16_to_float(0x7E00)));
  for (std::uint32_t h = 0; h < 0x7C00; ++h) {  // every finite positive half survives a round trip
    REQUIRE(float16_from_float(float16_to_float(static_cast<std::uint16_t>(h))) == h);
  }
}

TEST_CASE("fields are packed MSB first - wider fields as little-endian bytes with the top bits last") {
  std::array<std::uint8_t, 4> buf{};
  BitWriter w(buf);
  w.write_unsigned(0x5, 3);    // 101
  w.write_unsigned(0xABC, 12); // bytes BC then the low nibble of 0x0A: 10111100 1010
  w.write_signed(-1, 2);       // 11
  CHECK(w.bit_count() == 17);
  // 101 10111100 1010 11 -> 10110111 10010101 1.......
  CHECK(buf[0] == 0xB7);
  CHECK(buf[1] == 0x95);
  CHECK((buf[2] & 0x80) == 0x80);
  BitReader r(buf);
  CHECK(r.read_unsigned(3) == 0x5);
  CHECK(r.read_unsigned(12) == 0xABC);
  CHECK(r.read_signed(2) == -1);
  CHECK_FALSE(r.underflow());
  r.read_unsigned(32);
  CHECK(r.underflow());
  std::array<std::uint8_t, 1> small{};
  BitWriter w2(small);
  w2.write_unsigned(0x1FF, 9);
  CHECK(w2.overflow());
}

TEST_CASE("NodeStatus encodes as uptime LE, health|mode|sub_mode, vendor code LE") {
  NodeStatus s;
  s.uptime_sec = 0x12345678;
  s.health = Health::warning;
  s.mode = Mode::maintenance;
  s.sub_mode = 5;
  s.vendor_specific_status_code = 0xBEEF;
  std::array<std::uint8_t, 8> buf{};
  REQUIRE(encode(s, buf) == 7);
  const std::array<std::uint8_t, 7> expect{0x78, 0x56, 0x34, 0x12, 0x55, 0xEF, 0xBE};
  CHECK(std::equal(expect.begin(), expect.end(), buf.begin()));
  const auto d = decode_node_status({buf.data(), 7});
  REQUIRE(d.ok());
  CHECK(d->uptime_sec == 0x12345678u);
  CHECK(d->health == Health::warning);
  CHECK(d->mode == Mode::maintenance);
  CHECK(d->sub_mode == 5);
  CHECK(d->vendor_specific_status_code == 0xBEEF);
  CHECK(decode_node_status({buf.data(), 6}).error().view() == "dronecan NodeStatus: too short");
  CHECK(decode_node_status({buf.data(), 8}).error().view() == "dronecan NodeStatus: too long");
  buf[4] = 0x20;  // mode 4: reserved
  CHECK(decode_node_status({buf.data(), 7}).error().view() == "dronecan NodeStatus: bad value");
  CHECK(decode_node_status({buf.data(), 7}).error().code() == hal::kit::Errc::invalid_data);
  CHECK(encode(s, std::span<std::uint8_t>(buf.data(), 6)) == 0);
}

TEST_CASE("range Measurement: 15 bytes with the orientation, type and reading bits where the DSDL puts them") {
  RangeMeasurement m;
  m.timestamp_us = 0x0102030405060708ull & 0x00FFFFFFFFFFFFFFull;
  m.sensor_id = 9;
  m.orientation = {-3, 0, 6};
  m.orientation_defined = true;
  m.field_of_view = 1.5f;
  m.sensor_type = RangeSensorType::lidar;
  m.reading_type = RangeReadingType::valid_range;
  m.range = 5.6f;
  std::array<std::uint8_t, 16> buf{};
  REQUIRE(encode(m, buf) == 15);
  const std::array<std::uint8_t, 15> expect{0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02,  // u56 LE
                                            0x09,                                      // sensor id
                                            0xE8, 0x0D,  // 11101 00000 00110 1
                                            0x00, 0x3E,  // fov 1.5
                                            0x11,        // 00010 001
                                            0x9A, 0x45}; // 5.6
  CHECK(std::equal(expect.begin(), expect.end(), buf.begin()));
  const auto d = decode_range_measurement({buf.data(), 15});
  REQUIRE(d.ok());
  CHECK(d->timestamp_us == m.timestamp_us);
  CHECK(d->orientation == m.orientation);
  CHECK(d->orientation_defined);
  CHECK(d->sensor_type == RangeSensorType::lidar);
  CHECK(d->reading_type == RangeReadingType::valid_range);
  CHECK(d->range == float16_to_float(0x459A));
  CHECK(decode_range_measurement({buf.data(), 14}).error().view() == "dronecan RangeMeasurement: too short");
  CHECK(decode_range_measurement({buf.data(), 16}).error().view() == "dronecan RangeMeasurement: too long");
}

TEST_CASE("BatteryInfo: seven halves, u11 flags and three u7 percentages packed across bytes, tail-array name") {
  BatteryInfo b;
  b.temperature = 300.0f;
  b.voltage = 16.5f;
  b.current = 12.25f;
  b.status_flags = 0x5A3;
  b.state_of_health_pct = 100;
  b.state_of_charge_pct = 55;
  b.state_of_charge_pct_stdev = 3;
  b.battery_id = 2;
  b.model_instance_id = 0xCAFEF00D;
  const char name[] = "LiPo4S";
  b.model_name_length = 6;
  std::memcpy(b.model_name.data(), name, 6);
  std::array<std::uint8_t, BatteryInfo::kMaxSize> buf{};
  REQUIRE(encode(b, buf) == 29);
  CHECK(buf[2] == (float16_from_float(16.5f) & 0xFF));
  CHECK(buf[3] == (float16_from_float(16.5f) >> 8));
  CHECK(buf[14] == 0xA3);  // flags, low byte
  CHECK(buf[15] == 0xB9);  // 101 1100100 0110111 0000011
  CHECK(buf[16] == 0x1B);
  CHECK(buf[17] == 0x83);
  CHECK(buf[18] == 2);
  CHECK(buf[19] == 0x0D);
  CHECK(buf[22] == 0xCA);
  CHECK(buf[23] == 'L');
  CHECK(buf[28] == 'S');
  const auto d = decode_battery_info({buf.data(), 29});
  REQUIRE(d.ok());
  CHECK(d->voltage == 16.5f);
  CHECK(d->current == 12.25f);
  CHECK(d->temperature == 300.0f);
  CHECK(d->status_flags == 0x5A3);
  CHECK(d->state_of_health_pct == 100);
  CHECK(d->state_of_charge_pct == 55);
  CHECK(d->state_of_charge_pct_stdev == 3);
  CHECK(d->model_instance_id == 0xCAFEF00Du);
  CHECK(d->name() == "LiPo4S");
  CHECK(decode_battery_info({buf.data(), 22}).error().view() == "dronecan BatteryInfo: too short");
  CHECK(decode_battery_info({buf.data(), 23}).ok());
  std::array<std::uint8_t, BatteryInfo::kMaxSize + 1> big{};
  CHECK(decode_battery_info(big).error().view() == "dronecan BatteryInfo: too long");
}

namespace {

std::vector<hal::CanFrame> split(std::uint16_t dtid, std::uint64_t sig, std::uint8_t src, std::uint8_t tid,
                                 std::span<const std::uint8_t> payload, hal::TimeNs t0 = 1000) {
  std::array<hal::CanFrame, kMaxTransferFrames> frames{};
  const std::size_t n = split_transfer({16, dtid, sig, src, tid}, payload, frames);
  std::vector<hal::CanFrame> v(frames.begin(), frames.begin() + static_cast<std::ptrdiff_t>(n));
  for (std::size_t i = 0; i < v.size(); ++i) v[i].timestamp = t0 + static_cast<hal::TimeNs>(i) * 1000;
  return v;
}

std::vector<std::uint8_t> range_payload() {
  RangeMeasurement m;
  m.range = 2.0f;
  m.reading_type = RangeReadingType::valid_range;
  std::vector<std::uint8_t> p(15);
  encode(m, p);
  return p;
}

const TransferReassembler::Subscription kSubs[] = {{kRangeMeasurementId, kRangeMeasurementSignature},
                                                   {kNodeStatusId, kNodeStatusSignature}};

}  // namespace

TEST_CASE("a 15-byte payload splits into three frames: CRC first, toggling, start and end marked") {
  const auto p = range_payload();
  const auto f = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 7, p);
  REQUIRE(f.size() == 3);
  CHECK(f[0].id == message_can_id(16, kRangeMeasurementId, 42));
  CHECK(f[0].len == 8);
  CHECK(f[1].len == 8);
  CHECK(f[2].len == 4);
  CHECK(f[0].data[7] == 0x87);
  CHECK(f[1].data[7] == 0x27);
  CHECK(f[2].data[3] == 0x47);
  const std::uint16_t crc = transfer_crc(kRangeMeasurementSignature, p);
  CHECK(f[0].data[0] == (crc & 0xFF));
  CHECK(f[0].data[1] == (crc >> 8));
  CHECK(f[0].data[2] == p[0]);
  const std::array<std::uint8_t, kMaxTransferPayload + 1> too_big{};
  std::array<hal::CanFrame, kMaxTransferFrames + 1> out{};
  CHECK(split_transfer({}, too_big, out) == 0);
}

TEST_CASE("the reassembler rebuilds a multi-frame transfer and hands out single frames directly") {
  TransferReassembler r(kSubs);
  const auto p = range_payload();
  Transfer t;
  RejectReason why{};
  const auto f = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 7, p, 5000);
  CHECK(r.accept(f[0], t, why) == Outcome::incomplete);
  CHECK(r.accept(f[1], t, why) == Outcome::incomplete);
  REQUIRE(r.accept(f[2], t, why) == Outcome::complete);
  CHECK(t.length == 15);
  CHECK(std::equal(p.begin(), p.end(), t.payload.begin()));
  CHECK(t.timestamp == 5000);
  CHECK(t.source_node == 42);
  CHECK(t.transfer_id == 7);

  std::array<std::uint8_t, 7> ns{};
  encode(NodeStatus{}, ns);
  const auto s = split(kNodeStatusId, kNodeStatusSignature, 42, 0, ns);
  REQUIRE(s.size() == 1);
  REQUIRE(r.accept(s[0], t, why) == Outcome::complete);
  CHECK(t.length == 7);
  CHECK(r.completed() == 2);
  CHECK(r.total_rejected() == 0);

  const auto other = split(1063, 0x1234, 42, 0, ns);  // a type nobody subscribed to
  CHECK(r.accept(other[0], t, why) == Outcome::ignored);
  CHECK(r.ignored() == 1);
  CHECK(r.total_rejected() == 0);
}

TEST_CASE("a corrupted byte fails the CRC and is counted as bad_crc") {
  TransferReassembler r(kSubs);
  auto f = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 1, range_payload());
  f[1].data[3] ^= 0x10;
  Transfer t;
  RejectReason why{};
  r.accept(f[0], t, why);
  r.accept(f[1], t, why);
  CHECK(r.accept(f[2], t, why) == Outcome::rejected);
  CHECK(why == RejectReason::bad_crc);
  CHECK(r.rejected(RejectReason::bad_crc) == 1);
}

TEST_CASE("frame-level garbage is rejected by reason: standard id, remote, empty, service, anonymous") {
  TransferReassembler r(kSubs);
  Transfer t;
  RejectReason why{};
  hal::CanFrame f;
  f.len = 1;
  f.data[0] = 0xC0;
  f.id = 0x123;
  f.extended = false;
  CHECK(r.accept(f, t, why) == Outcome::rejected);
  CHECK(why == RejectReason::not_extended);
  f.extended = true;
  f.remote = true;
  CHECK(r.accept(f, t, why) == Outcome::rejected);
  CHECK(why == RejectReason::remote_frame);
  f.remote = false;
  f.len = 0;
  f.id = message_can_id(16, kNodeStatusId, 5);
  CHECK(r.accept(f, t, why) == Outcome::rejected);
  CHECK(why == RejectReason::empty_frame);
  f.len = 1;
  f.id = 0x1801558A;
  CHECK(r.accept(f, t, why) == Outcome::rejected);
  CHECK(why == RejectReason::service_frame);
  f.id = 0x18015500;
  CHECK(r.accept(f, t, why) == Outcome::rejected);
  CHECK(why == RejectReason::anonymous_frame);
  CHECK(r.total_rejected() == 5);
}

TEST_CASE("toggle and transfer-id errors are rejected - a repeated frame does not spoil the transfer") {
  TransferReassembler r(kSubs);
  auto f = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 9, range_payload());
  Transfer t;
  RejectReason why{};

  SECTION("a continuation without its start") {
    CHECK(r.accept(f[1], t, why) == Outcome::rejected);
    CHECK(why == RejectReason::missed_start);
  }
  SECTION("a repeated middle frame is a toggle error, then the transfer completes") {
    r.accept(f[0], t, why);
    r.accept(f[1], t, why);
    CHECK(r.accept(f[1], t, why) == Outcome::rejected);
    CHECK(why == RejectReason::bad_toggle);
    CHECK(r.accept(f[2], t, why) == Outcome::complete);
  }
  SECTION("a start frame with the toggle set") {
    f[0].data[7] |= 0x20;
    CHECK(r.accept(f[0], t, why) == Outcome::rejected);
    CHECK(why == RejectReason::bad_toggle);
  }
  SECTION("a continuation of another transfer id") {
    r.accept(f[0], t, why);
    f[1].data[7] = static_cast<std::uint8_t>((f[1].data[7] & 0xE0) | 10);
    CHECK(r.accept(f[1], t, why) == Outcome::rejected);
    CHECK(why == RejectReason::unexpected_transfer_id);
  }
  SECTION("the same transfer again (same id, soon after) is stale; the next id is accepted") {
    for (const auto& fr : f) r.accept(fr, t, why);
    CHECK(r.completed() == 1);
    CHECK(r.accept(f[0], t, why) == Outcome::rejected);
    CHECK(why == RejectReason::stale_transfer_id);
    const auto g = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 10, range_payload(), 9000);
    for (const auto& fr : g) r.accept(fr, t, why);
    CHECK(r.completed() == 2);
  }
  SECTION("a new start while a transfer is in progress interrupts it") {
    r.accept(f[0], t, why);
    const auto g = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 10, range_payload(), 9000);
    for (const auto& fr : g) r.accept(fr, t, why);
    CHECK(r.completed() == 1);
    CHECK(r.rejected(RejectReason::interrupted_transfer) == 1);
  }
}

TEST_CASE("a transfer whose next frame comes after the timeout is abandoned and counted") {
  TransferReassembler r(kSubs, 100 * hal::kNsPerMs);
  auto f = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 3, range_payload());
  Transfer t;
  RejectReason why{};
  r.accept(f[0], t, why);
  f[1].timestamp = f[0].timestamp + 200 * hal::kNsPerMs;
  CHECK(r.accept(f[1], t, why) == Outcome::rejected);
  CHECK(why == RejectReason::missed_start);
  CHECK(r.rejected(RejectReason::transfer_timeout) == 1);
  // After a timeout the same transfer id is welcome again (a restarted sender).
  const auto g = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 3, range_payload(),
                       f[0].timestamp + 2 * hal::kNsPerS);
  for (const auto& fr : g) r.accept(fr, t, why);
  CHECK(r.completed() == 1);
}

TEST_CASE("interleaved transfers from two senders are reassembled apart") {
  TransferReassembler r(kSubs);
  const auto p = range_payload();
  const auto a = split(kRangeMeasurementId, kRangeMeasurementSignature, 42, 1, p);
  const auto b = split(kRangeMeasurementId, kRangeMeasurementSignature, 43, 1, p);
  Transfer t;
  RejectReason why{};
  int done = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    done += r.accept(a[i], t, why) == Outcome::complete;
    done += r.accept(b[i], t, why) == Outcome::complete;
  }
  CHECK(done == 2);
  CHECK(r.total_rejected() == 0);
}

TEST_CASE("a too long transfer is cut off as too_long") {
  TransferReassembler r(kSubs);
  hal::CanFrame f;
  f.id = message_can_id(16, kRangeMeasurementId, 42);
  f.len = 8;
  f.data[7] = encode_tail({true, false, false, 0});
  Transfer t;
  RejectReason why{};
  REQUIRE(r.accept(f, t, why) == Outcome::incomplete);
  bool toggle = true;
  Outcome o = Outcome::incomplete;
  for (int i = 0; i < 12 && o == Outcome::incomplete; ++i) {
    f.data[7] = encode_tail({false, false, toggle, 0});
    toggle = !toggle;
    o = r.accept(f, t, why);
  }
  CHECK(o == Outcome::rejected);
  CHECK(why == RejectReason::too_long);
}
