// The endpoint over the real termios backend on a pseudo-terminal (the
// vehicle's --gcs serial:TTY): the ground station on the pty's master writes
// frames in pieces with noise between them; the step allocates nothing while
// telemetry, heartbeats and signed commands flow.
#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <thread>

#include "firmware/ground_link/ground_link.hpp"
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
