// The endpoint over the real termios backend on a pseudo-terminal (the
// vehicle's --gcs serial:TTY): the ground station on the pty's master writes
// frames in pieces with noise between them; the step allocates nothing while
// telemetry, heartbeats and signed commands flow.
#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <string>
#include <thread>

#include "firmware/ground_link/ground_link.hpp"
#include "firmware/ground_link/radio_watch.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/posix/serial/pty_pair.hpp"
#include "hal/serial_stream_port.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/firmware/ground_link/alloc_loop.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace firmware;
namespace ml = drivers::mavlink;
using ground_link_alloc::encode_gcs;

TEST_CASE("over a serial tty the endpoint answers signed commands sent in pieces, and its step allocates nothing") {
  hal::posix::PtyPair pty;
  REQUIRE(pty.open() == 0);
  hal::posix::PosixSerialPort tty;
  REQUIRE(tty.open(pty.path().c_str(), hal::kDefaultRadioBaud).ok());
  // The port paces its frames on the loop's time (in.now below), not the wall clock the test outruns.
  hal::VirtualClock clock(hal::kNsPerS);
  hal::SerialStreamPort port(tty, clock, hal::kDefaultRadioBaud);

  GroundLinkConfig cfg = ground_link_alloc::signed_config();
  cfg.datagram_boundaries = false;
  ground_link_alloc::CountingSink sink;
  GroundLink link(cfg, port, sink, nullptr);
  ground_link_alloc::GroundStation gs;
  // The vehicle's frames as the ground station's stream decoder reads them off the master.
  const auto master = [&pty](std::uint8_t* buf, std::size_t capacity) -> std::size_t {
    const long n = pty.read_some(buf, capacity, 0);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  };

  ml::Heartbeat hb;
  hb.type = mav::kTypeGcs;
  ml::CommandLong land;
  land.command = mav::kCmdNavLand;
  land.target_system = 1;
  GroundLinkInputs in = ground_link_alloc::first_inputs();
  std::array<std::uint8_t, 2 * ml::kMaxFrameBytes + 8> out{};
  std::uint8_t seq = 0;
  const std::array<std::uint8_t, 5> noise{0x13, 0xFD, 0x40, 0xFE, 0x02};
  link.step(in);  // the first step outside the count (its first-time set-up)
  test_support::AllocationCounter allocations;
  ground_link_alloc::run_steps(
      link, in, 200,
      [&](int i) {
        clock.advance_to(in.now);
        if (i % 10 != 0) return;
        // A heartbeat, noise, and a signed command, written in two pieces that split the command.
        std::size_t n = encode_gcs(hb, nullptr, seq++, out.data());
        for (std::uint8_t b : noise) out[n++] = b;
        n += encode_gcs(land, &gs.signer, seq++, out.data() + n);
        const std::size_t cut = n - 17;
        REQUIRE(pty.write_all(out.data(), cut, 100 * hal::kNsPerMs));
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        link.step(in);
        REQUIRE(pty.write_all(out.data() + cut, n - cut, 100 * hal::kNsPerMs));
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      },
      [&] { gs.drain(master, false); });
  const std::size_t allocated = allocations.count();
  CHECK(allocated == 0);
  CHECK(sink.n == 20);
  CHECK(link.counters().commands_accepted == 20);
  CHECK(link.counters().gcs_heartbeats == 20);
  CHECK(link.counters().decode_errors >= 20);  // the noise
  CHECK(link.link_alive());
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  gs.drain(master, false);
  CHECK(gs.by_id[ml::CommandAck::kId] == 20);
  CHECK(gs.by_id[ml::Heartbeat::kId] >= 2);
  CHECK(gs.by_id[ml::Attitude::kId] >= 19);
  CHECK(link.counters().send_failures == 0);
  CHECK(port.counters().short_writes == 0);
  CHECK(port.counters().paced_drops == 0);
}

TEST_CASE("a tty radio that hangs up and comes back at the same path is reopened without allocating or waiting") {
  char dir[] = "/tmp/mav-radio-XXXXXX";
  REQUIRE(mkdtemp(dir) != nullptr);
  const std::string radio = std::string(dir) + "/radio";  // as udev's /dev/serial/by-id name
  hal::posix::PtyPair pty;
  REQUIRE(pty.open(radio) == 0);
  hal::posix::PosixSerialPort tty;
  REQUIRE(tty.open(radio.c_str(), hal::kDefaultRadioBaud).ok());
  hal::VirtualClock clock(hal::kNsPerS);
  hal::SerialStreamPort port(tty, clock, hal::kDefaultRadioBaud);
  port.reopen(radio, hal::kDefaultRadioBaud, 500 * hal::kNsPerMs);

  GroundLinkConfig cfg = ground_link_alloc::signed_config();
  cfg.datagram_boundaries = false;
  ground_link_alloc::CountingSink sink;
  GroundLink link(cfg, port, sink, nullptr);
  RadioWatch watch;
  std::array<char, 160> line{};
  int lines = 0;
  ground_link_alloc::GroundStation gs;
  const auto master = [&pty](std::uint8_t* buf, std::size_t capacity) -> std::size_t {
    const long n = pty.read_some(buf, capacity, 0);
    return n > 0 ? static_cast<std::size_t>(n) : 0;
  };
  GroundLinkInputs in;
  in.now = hal::kNsPerS;
  in.unix_ns = ground_link_alloc::kUnixNs;
  hal::TimeNs slowest = 0;
  auto step = [&](int n) {
    for (int i = 0; i < n; ++i) {
      in.now += 10 * hal::kNsPerMs;
      in.unix_ns += 10 * hal::kNsPerMs;
      clock.advance_to(in.now);
      const auto t0 = std::chrono::steady_clock::now();
      link.step(in);
      if (watch.step(port, link, line.data(), line.size())) ++lines;
      const auto dt = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0);
      if (dt.count() > slowest) slowest = dt.count();
      if (pty.is_open()) gs.drain(master, false);
    }
  };
  link.step(in);  // the first step outside the count (its first-time set-up)
  step(20);
  REQUIRE(link.counters().frames_out > 0);
  test_support::AllocationCounter gone;
  pty.hang_up();  // the radio unplugged: the master closes, the link path disappears
  step(200);      // 2 s of virtual time
  const std::size_t allocated_gone = gone.count();
  CHECK(port.lost());
  CHECK(port.counters().losses == 1);
  CHECK(port.counters().reopens == 0);
  CHECK(port.counters().reopen_attempts >= 4);
  CHECK(port.counters().reopen_attempts <= 5);  // every 0.5 s, not every step
  CHECK(lines == 1);
  REQUIRE(pty.open(radio) == 0);  // plugged back: a new pty behind the same path
  test_support::AllocationCounter back;
  step(60);
  ml::Heartbeat hb;
  hb.type = mav::kTypeGcs;
  ml::CommandLong land;
  land.command = mav::kCmdNavLand;
  land.target_system = 1;
  std::array<std::uint8_t, 2 * ml::kMaxFrameBytes> out{};
  std::size_t n = encode_gcs(hb, nullptr, 0, out.data());
  n += encode_gcs(land, &gs.signer, 1, out.data() + n);
  REQUIRE(pty.write_all(out.data(), n, 100 * hal::kNsPerMs));
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  step(20);
  const std::size_t allocated_back = back.count();
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  gs.drain(master, false);
  CHECK_FALSE(port.lost());
  CHECK(port.counters().reopens == 1);
  CHECK(lines == 2);
  CHECK(std::string(line.data()).find("radio back") != std::string::npos);
  CHECK(sink.n == 1);
  CHECK(gs.by_id[ml::CommandAck::kId] == 1);
  CHECK(gs.by_id[ml::Statustext::kId] >= 1);
  CHECK(allocated_gone == 0);
  CHECK(allocated_back == 0);
  // No step waits on the vanished device or on its reopening (a blocking open or read would take seconds).
  INFO("slowest step " << slowest << " ns");
  CHECK(slowest < 20 * hal::kNsPerMs);
  std::printf("tty radio reopen: slowest ground-link step %lld us over %llu reopen attempts\n",
              static_cast<long long>(slowest / 1000), static_cast<unsigned long long>(port.counters().reopen_attempts));
  pty.hang_up();
  rmdir(dir);
}
