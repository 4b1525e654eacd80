// The endpoint over a serial radio: hal::SerialStreamPort on the in-process
// sim SerialLink (paced at the baud rate on a virtual clock), the test ground
// station writing and reading the line's device end as a byte stream.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "firmware/ground_link/ground_link.hpp"
#include "firmware/ground_link/radio_watch.hpp"
#include "hal/serial_stream_port.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/firmware/ground_link/link_rig.hpp"

using namespace firmware;
using namespace test_ground_link;

namespace {

constexpr const char* kRadio = "/dev/ttyRadio0";

// The vehicle's GroundLink on the host end of a sim serial line; the ground
// station (its encoder, signer and a stream decoder) on the device end.
struct SerialRig {
  explicit SerialRig(std::uint32_t baud = hal::kDefaultRadioBaud, std::size_t capacity = 16384, std::size_t burst = 512,
                     GroundLinkConfig c = stream_config())
      : clock(1 * hal::kNsPerS), line(clock, kRadio, baud, capacity), opened(line.host().open(kRadio, baud).ok()),
        port(line.host(), clock, baud, burst), gcs(wire), link(c, port, sink, &tracker) {
    gcs.signer.key = vehicle_key();
    gcs.signer.link_id = 3;
    gcs.signer.timestamp = ml::signing_timestamp_from_unix_ns(kUnixNs);
    gcs.decoder.set_signing_key(vehicle_key());
    in.unix_ns = kUnixNs;
  }
  static GroundLinkConfig stream_config() {
    GroundLinkConfig c = keyed();
    c.datagram_boundaries = false;  // a byte stream: frames span reads
    return c;
  }
  // Bytes towards the vehicle, as the ground station's radio sends them.
  void to_vehicle(const std::vector<std::uint8_t>& bytes) { REQUIRE(line.device().write(bytes.data(), bytes.size())); }
  void step(hal::TimeNs dt = 10 * kMs) {
    in.now = clock.now();
    link.step(in);
    clock.advance_by(dt);
    in.unix_ns += dt;
    drain();
  }
  // What reached the ground station so far, decoded as a stream (no flush: no datagrams).
  void drain() {
    std::uint8_t buf[512];
    for (;;) {
      const long n = line.device().read(buf, sizeof buf, 0);
      if (n <= 0) return;
      for (long k = 0; k < n; ++k) {
        for (auto e = gcs.decoder.feed(buf[k]); e != ml::MavlinkEvent::none; e = gcs.decoder.next()) {
          if (e == ml::MavlinkEvent::frame) gcs.frames.push_back(gcs.decoder.frame());
        }
      }
    }
  }
  hal::VirtualClock clock;
  hal::sim::SerialLink line;
  bool opened;
  hal::SerialStreamPort port;
  Wire wire;  // unused: the Gcs helper's encoder only
  Gcs gcs;
  RecordingSink sink;
  hal::SpscRing<estimation::fusion::TrackerInput> tracker{16};
  GroundLink link;
  GroundLinkInputs in;
};

ml::CommandLong mission_start() {
  ml::CommandLong c;
  c.command = mav::kCmdMissionStart;
  c.target_system = 1;
  c.target_component = 1;
  return c;
}

}  // namespace

TEST_CASE("the serial spec is a path and an optional baud rate that defaults to 57600") {
  std::string path, why;
  std::uint32_t baud = 0;
  REQUIRE(hal::parse_serial_spec("/dev/ttyUSB0", path, baud, why));
  CHECK(path == "/dev/ttyUSB0");
  CHECK(baud == 57600);
  REQUIRE(hal::parse_serial_spec("/dev/ttyAMA0:115200", path, baud, why));
  CHECK(path == "/dev/ttyAMA0");
  CHECK(baud == 115200);
  // A ':' not followed by digits only belongs to the path (udev's by-path names have them).
  REQUIRE(hal::parse_serial_spec("/dev/serial/by-path/pci-0000:00:14.0-usb-0:2:1.0-port0", path, baud, why));
  CHECK(path == "/dev/serial/by-path/pci-0000:00:14.0-usb-0:2:1.0-port0");
  CHECK(baud == 57600);
  CHECK_FALSE(hal::parse_serial_spec("", path, baud, why));
  CHECK(why == "no device path");
  CHECK_FALSE(hal::parse_serial_spec(":57600", path, baud, why));
  CHECK_FALSE(hal::parse_serial_spec("/dev/ttyS0:0", path, baud, why));
  CHECK(why.find("baud rate 0") != std::string::npos);
}

TEST_CASE("over a serial radio a signed command behind noise is answered and the heartbeat streams") {
  SerialRig r;
  REQUIRE(r.opened);
  r.gcs.heartbeat();  // into wire.to_vehicle: moved onto the line below
  std::vector<std::uint8_t> bytes = r.wire.to_vehicle.front();
  r.wire.to_vehicle.clear();
  // Radio noise between the frames, with a false v2 start and a false v1 start in it.
  for (std::uint8_t b : {0x00, 0x55, 0xFD, 0x09, 0x13, 0xFE, 0x21, 0xAA}) bytes.push_back(b);
  const std::vector<std::uint8_t> start = r.gcs.encode(mission_start(), true);
  bytes.insert(bytes.end(), start.begin(), start.end());
  r.to_vehicle(bytes);
  // At 57600 baud 5.76 bytes arrive each millisecond: a 10 ms step reads part of a frame at a time.
  for (int i = 0; i < 200; ++i) r.step();  // 2 s
  CHECK(r.link.counters().datagrams_in > 1);  // the frames came over several reads
  CHECK(r.link.counters().gcs_heartbeats == 1);
  CHECK(r.link.link_alive());
  REQUIRE(r.sink.got.size() == 1);
  CHECK(r.sink.got[0] == GroundCommand::mission_start);
  CHECK(r.link.counters().commands_accepted == 1);
  CHECK(r.link.counters().decode_errors >= 1);  // the noise, counted
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].command == mav::kCmdMissionStart);
  CHECK(acks[0].result == mav::kResultAccepted);
  // The telemetry came back over the same line, signed, one HEARTBEAT a second.
  const std::size_t heartbeats = r.gcs.count(ml::Heartbeat::kId);
  CHECK(heartbeats >= 2);
  CHECK(heartbeats <= 3);
  CHECK(r.gcs.frames.front().auth == ml::Auth::verified);
  CHECK(r.link.counters().send_failures == 0);
  CHECK(r.port.counters().short_writes == 0);
}

TEST_CASE("an unsigned command over the serial radio is denied as over udp") {
  SerialRig r;
  REQUIRE(r.opened);
  r.to_vehicle(r.gcs.encode(mission_start(), false));
  for (int i = 0; i < 50; ++i) r.step();
  CHECK(r.sink.got.empty());
  CHECK(r.link.counters().commands_unsigned == 1);
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].result == mav::kResultDenied);
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(CommandDenial::not_signed));
}

TEST_CASE("the default telemetry over a 57600-baud line keeps up with the wire and leaves half of it free") {
  SerialRig r;
  REQUIRE(r.opened);
  r.in.position_valid = true;
  for (int i = 0; i < 1000; ++i) r.step();  // 10 s
  const double sent = static_cast<double>(r.link.counters().bytes_out);
  const double arrived = static_cast<double>(r.line.bytes_to_device());
  const double per_s = arrived / 10.0;
  const double wire = 57600.0 / 10.0;  // 8N1
  INFO("telemetry over serial " << per_s << " B/s of the line's " << wire << " B/s");
  CHECK(per_s > 500);
  CHECK(per_s < 0.5 * wire);
  // Nothing queues up: all but the last step's bytes are across (no backlog grows).
  CHECK(sent - arrived < 200);
  CHECK(r.link.counters().send_failures == 0);
  CHECK(r.port.counters().paced_drops == 0);
  CHECK(r.port.counters().short_writes == 0);
  CHECK(r.gcs.count(ml::Attitude::kId) >= 99);
}

TEST_CASE("a line too slow for the telemetry carries whole frames at its rate and drops the rest whole, counted") {
  // 9600 baud (960 B/s) with a 256-byte transmit buffer: the default
  // telemetry (about 1.3 kB/s) does not fit. Paced at the line's rate, the
  // frames beyond it are dropped whole: none is cut, so all that arrive decode.
  SerialRig r(9600, 256, 256);
  REQUIRE(r.opened);
  r.in.position_valid = true;
  for (int i = 0; i < 500; ++i) r.step();  // 5 s
  CHECK(r.port.counters().paced_drops > 0);
  CHECK(r.port.counters().short_writes == 0);
  CHECK(r.link.counters().send_failures == r.port.counters().paced_drops);
  std::uint64_t errors = 0;
  for (const std::uint64_t e : r.gcs.decoder.error_counts()) errors += e;
  CHECK(errors == 0);
  CHECK(r.gcs.decoder.garbage_bytes() == 0);
  // The line ran near its rate with whole frames: 4800 bytes in 5 s.
  const double arrived = static_cast<double>(r.line.bytes_to_device());
  INFO("arrived " << arrived << " bytes in " << r.gcs.frames.size() << " frames");
  CHECK(arrived > 0.8 * 4800);
  CHECK(arrived <= 4800 + 256);
  CHECK(r.gcs.frames.size() > 60);
  // The heartbeat goes first in a step: it got through each second.
  CHECK(r.gcs.count(ml::Heartbeat::kId) >= 4);
  // And the uplink still works: a signed command is answered.
  r.to_vehicle(r.gcs.encode(mission_start(), true));
  for (int i = 0; i < 100; ++i) r.step();
  CHECK(r.sink.got.size() == 1);
  CHECK(r.link.counters().commands_accepted == 1);
  CHECK(r.gcs.count(ml::CommandAck::kId) == 1);
}

TEST_CASE("a serial radio that went away reads and writes as i/o errors, counted, without stopping the endpoint") {
  SerialRig r;
  REQUIRE(r.opened);
  r.step();
  const std::uint64_t out = r.link.counters().frames_out;
  CHECK(out > 0);
  r.line.device().unplug();
  for (int i = 0; i < 10; ++i) r.step();
  CHECK(r.port.counters().errors > 0);
  CHECK(r.link.counters().receive_failures > 0);
  CHECK(r.link.counters().send_failures > 0);
  CHECK(r.link.counters().frames_out == out);
}

TEST_CASE("a serial radio unplugged and plugged back is reopened at most once a second and the link works again") {
  SerialRig r;
  REQUIRE(r.opened);
  r.port.reopen(kRadio, hal::kDefaultRadioBaud, 1 * hal::kNsPerS);
  RadioWatch watch;
  std::vector<std::string> lines;
  char line[160];
  auto step = [&](int n) {
    for (int i = 0; i < n; ++i) {
      r.step();
      if (watch.step(r.port, r.link, line, sizeof line)) lines.emplace_back(line);
    }
  };
  step(10);
  REQUIRE(r.link.counters().frames_out > 0);
  r.line.device().unplug();
  step(300);  // 3 s without the radio
  CHECK(r.port.lost());
  CHECK(r.port.counters().losses == 1);
  CHECK(r.port.counters().reopens == 0);
  // One attempt at the first step after the loss, then one a second: 4 in 3 s, not one a step.
  CHECK(r.port.counters().reopen_attempts >= 3);
  CHECK(r.port.counters().reopen_attempts <= 4);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].find("radio went away") != std::string::npos);
  const std::uint64_t out_while_gone = r.link.counters().frames_out;
  REQUIRE(r.line.device().plug() == 0);
  step(110);  // the next attempt within a second finds it
  CHECK_FALSE(r.port.lost());
  CHECK(r.port.counters().reopens == 1);
  REQUIRE(lines.size() == 2);
  CHECK(lines[1].find("radio back after 3.") != std::string::npos);
  CHECK(r.link.counters().frames_out > out_while_gone);  // telemetry flows again
  bool told = false;
  for (const auto& t : r.gcs.all<ml::Statustext>()) {
    const std::string text(t.text.data(), strnlen(t.text.data(), t.text.size()));
    told = told || text.find("radio back after 3.") != std::string::npos;
  }
  CHECK(told);  // the ground station hears of the outage once the radio is back
  // And a signed command over it is answered.
  r.to_vehicle(r.gcs.encode(mission_start(), true));
  step(50);
  CHECK(r.link.counters().commands_accepted == 1);
  CHECK(r.gcs.count(ml::CommandAck::kId) == 1);
}
