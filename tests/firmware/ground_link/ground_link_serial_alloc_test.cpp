// The endpoint over the real termios backend on a pseudo-terminal (the
// vehicle's --gcs serial:TTY): the ground station on the pty's master writes
// frames in pieces with noise between them; the step allocates nothing while
// telemetry, heartbeats and signed commands flow.
#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <thread>
#include <vector>

#include "firmware/ground_link/ground_link.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/posix/serial/pty_pair.hpp"
#include "hal/serial_stream_port.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace firmware;
namespace ml = drivers::mavlink;

namespace {
constexpr std::int64_t kUnixNs = 1'750'000'000LL * 1'000'000'000LL;

struct CountingSink final : CommandSink {
  int n = 0;
  CommandOutcome submit(GroundCommand, const firmware::CommandArgs&) noexcept override {
    ++n;
    return CommandOutcome::accepted;
  }
  control::MissionLimits mission_limits() const noexcept override { return {}; }
  bool offer_mission(const control::Mission*) noexcept override { return false; }
  HandoverState handover() noexcept override { return HandoverState::refused; }
  void set_current_waypoint(int) noexcept override {}
};

template <class M>
std::size_t encode(const M& m, ml::Signer* signer, std::uint8_t seq, std::uint8_t* out) {
  ml::FrameHeader h;
  h.seq = seq;
  h.system_id = 255;
  h.component_id = 190;
  return ml::encode(m, h, out, ml::kMaxFrameBytes, signer);
}

// The vehicle's frames as the ground station's stream decoder reads them off the master.
struct Drain {
  ml::MavlinkDecoder d;
  std::array<std::size_t, 256> by_id{};
  std::array<std::uint8_t, 2048> buf{};
  void run(hal::posix::PtyPair& pty) {
    for (;;) {
      const long n = pty.read_some(buf.data(), buf.size(), 0);
      if (n <= 0) return;
      for (long i = 0; i < n; ++i)
        for (auto e = d.feed(buf[static_cast<std::size_t>(i)]); e != ml::MavlinkEvent::none; e = d.next())
          if (e == ml::MavlinkEvent::frame) ++by_id[d.frame().msgid & 0xFF];
    }
  }
};
}  // namespace

TEST_CASE("over a serial tty the endpoint answers signed commands sent in pieces, and its step allocates nothing") {
  ml::SigningKey key;
  key.fill(0x5A);
  hal::posix::PtyPair pty;
  REQUIRE(pty.open() == 0);
  hal::posix::PosixSerialPort tty;
  REQUIRE(tty.open(pty.path().c_str(), hal::kDefaultRadioBaud).ok());
  // The port paces its frames on the loop's time (in.now below), not the wall clock the test outruns.
  hal::VirtualClock clock(hal::kNsPerS);
  hal::SerialStreamPort port(tty, clock, hal::kDefaultRadioBaud);

  GroundLinkConfig cfg;
  cfg.have_key = true;
  cfg.key = key;
  cfg.datagram_boundaries = false;
  CountingSink sink;
  GroundLink link(cfg, port, sink, nullptr);
  ml::Signer signer;
  signer.key = key;
  signer.timestamp = ml::signing_timestamp_from_unix_ns(kUnixNs);
  Drain drain;
  drain.d.set_signing_key(key);

  ml::Heartbeat hb;
  hb.type = mav::kTypeGcs;
  ml::CommandLong land;
  land.command = mav::kCmdNavLand;
  land.target_system = 1;
  GroundLinkInputs in;
  in.now = hal::kNsPerS;
  in.unix_ns = kUnixNs;
  in.position_valid = true;
  std::array<std::uint8_t, 2 * ml::kMaxFrameBytes + 8> out{};
  std::uint8_t seq = 0;
  const std::array<std::uint8_t, 5> noise{0x13, 0xFD, 0x40, 0xFE, 0x02};
  link.step(in);  // the first step outside the count (its first-time set-up)
  test_support::AllocationCounter allocations;
  for (int i = 0; i < 200; ++i) {
    in.now += 10 * hal::kNsPerMs;
    in.unix_ns += 10 * hal::kNsPerMs;
    clock.advance_to(in.now);
    if (i % 10 == 0) {
      // A heartbeat, noise, and a signed command, written in two pieces that split the command.
      std::size_t n = encode(hb, nullptr, seq++, out.data());
      for (std::uint8_t b : noise) out[n++] = b;
      n += encode(land, &signer, seq++, out.data() + n);
      const std::size_t cut = n - 17;
      REQUIRE(pty.write_all(out.data(), cut, 100 * hal::kNsPerMs));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      link.step(in);
      REQUIRE(pty.write_all(out.data() + cut, n - cut, 100 * hal::kNsPerMs));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    link.step(in);
    drain.run(pty);
  }
  const std::size_t allocated = allocations.count();
  CHECK(allocated == 0);
  CHECK(sink.n == 20);
  CHECK(link.counters().commands_accepted == 20);
  CHECK(link.counters().gcs_heartbeats == 20);
  CHECK(link.counters().decode_errors >= 20);  // the noise
  CHECK(link.link_alive());
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  drain.run(pty);
  CHECK(drain.by_id[ml::CommandAck::kId] == 20);
  CHECK(drain.by_id[ml::Heartbeat::kId] >= 2);
  CHECK(drain.by_id[ml::Attitude::kId] >= 19);
  CHECK(link.counters().send_failures == 0);
  CHECK(port.counters().short_writes == 0);
  CHECK(port.counters().paced_drops == 0);
}
