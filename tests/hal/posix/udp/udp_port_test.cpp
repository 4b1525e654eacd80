// The UDP backend over 127.0.0.1 (loopback UDP works on this machine and in
// the image's guest, so these are real sockets, not a system-call seam).
#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include "hal/posix/udp/udp_port.hpp"

using hal::DatagramAddress;
using hal::DatagramError;
using hal::posix::UdpConfig;
using hal::posix::UdpPort;

namespace {
constexpr std::uint32_t kLoopback = 0x7F000001;

UdpConfig loopback(std::uint16_t peer_port = 0) {
  UdpConfig c;
  c.local = {kLoopback, 0};
  if (peer_port != 0) c.peer = {kLoopback, peer_port};
  return c;
}

// Polls (the port never waits) until a datagram arrives or a second passes.
hal::DatagramResult receive_soon(UdpPort& p, std::uint8_t* buf, std::size_t cap) {
  hal::DatagramResult r;
  for (int i = 0; i < 1000; ++i) {
    r = p.receive(buf, cap);
    if (r.error != DatagramError::would_block) return r;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return r;
}
}  // namespace

TEST_CASE("udp addresses parse as dotted quads with the ground station's port by default") {
  DatagramAddress a;
  REQUIRE(hal::posix::parse_udp_address("192.168.1.20", a));
  CHECK(a.ipv4 == 0xC0A80114u);
  CHECK(a.port == 14550);
  REQUIRE(hal::posix::parse_udp_address("127.0.0.1:14551", a));
  CHECK(a.ipv4 == kLoopback);
  CHECK(a.port == 14551);
  const DatagramAddress before = a;
  for (const char* bad : {"", "localhost", "1.2.3", "1.2.3.4.5", "256.1.1.1", "1.2.3.4:", "1.2.3.4:0", "1.2.3.4:65536",
                          "1.2.3.4:12x", "1.2.3.4 ", "1..2.3"}) {
    INFO(bad);
    CHECK_FALSE(hal::posix::parse_udp_address(bad, a));
    CHECK(a == before);
  }
}

TEST_CASE("a datagram goes to the configured peer whole and comes back with its source") {
  UdpPort gcs;
  REQUIRE(gcs.open(loopback()).ok());
  UdpPort vehicle;
  REQUIRE(vehicle.open(loopback(gcs.local_port())).ok());
  REQUIRE(vehicle.local_port() != 0);

  const std::array<std::uint8_t, 5> msg{0xFD, 1, 2, 3, 0};
  const auto s = vehicle.send(msg.data(), msg.size());
  REQUIRE(s.ok());
  CHECK(s.bytes == msg.size());
  std::array<std::uint8_t, 64> buf{};
  const auto r = receive_soon(gcs, buf.data(), buf.size());
  REQUIRE(r.ok());
  CHECK(r.bytes == msg.size());
  CHECK(std::memcmp(buf.data(), msg.data(), msg.size()) == 0);
  CHECK(r.from == DatagramAddress{kLoopback, vehicle.local_port()});
  CHECK(vehicle.sent() == 1);
  CHECK(gcs.received() == 1);
}

TEST_CASE("without a configured peer the port answers whoever spoke first and keeps that peer") {
  UdpPort vehicle;
  REQUIRE(vehicle.open(loopback()).ok());
  CHECK_FALSE(vehicle.has_peer());
  const std::uint8_t b = 7;
  const auto no_peer = vehicle.send(&b, 1);
  CHECK(no_peer.error == DatagramError::no_peer);
  CHECK(vehicle.errors(DatagramError::no_peer) == 1);

  UdpPort gcs, other;
  REQUIRE(gcs.open(loopback(vehicle.local_port())).ok());
  REQUIRE(other.open(loopback(vehicle.local_port())).ok());
  REQUIRE(gcs.send(&b, 1).ok());
  std::array<std::uint8_t, 16> buf{};
  REQUIRE(receive_soon(vehicle, buf.data(), buf.size()).ok());
  REQUIRE(vehicle.has_peer());
  CHECK(vehicle.peer_learnt());
  CHECK(vehicle.peer() == DatagramAddress{kLoopback, gcs.local_port()});

  // A second source is delivered and counted, but does not take the link over.
  REQUIRE(other.send(&b, 1).ok());
  const auto r = receive_soon(vehicle, buf.data(), buf.size());
  REQUIRE(r.ok());
  CHECK(r.from.port == other.local_port());
  CHECK(vehicle.foreign() == 1);
  CHECK(vehicle.peer().port == gcs.local_port());

  REQUIRE(vehicle.send(&b, 1).ok());
  const auto back = receive_soon(gcs, buf.data(), buf.size());
  REQUIRE(back.ok());
  CHECK(buf[0] == 7);
}

TEST_CASE("receive never waits: an empty socket says would-block at once and counts no error") {
  UdpPort p;
  REQUIRE(p.open(loopback()).ok());
  std::array<std::uint8_t, 16> buf{};
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = p.receive(buf.data(), buf.size());
  const auto dt = std::chrono::steady_clock::now() - t0;
  CHECK(r.error == DatagramError::would_block);
  CHECK(dt < std::chrono::milliseconds(50));
  CHECK(p.errors(DatagramError::would_block) == 0);
}

TEST_CASE("a datagram larger than the buffer is reported truncated and counted, not passed on cut") {
  UdpPort rx;
  REQUIRE(rx.open(loopback()).ok());
  UdpPort tx;
  REQUIRE(tx.open(loopback(rx.local_port())).ok());
  std::vector<std::uint8_t> big(300, 0xAA);
  REQUIRE(tx.send(big.data(), big.size()).ok());
  std::array<std::uint8_t, 280> buf{};
  const auto r = receive_soon(rx, buf.data(), buf.size());
  CHECK(r.error == DatagramError::truncated);
  CHECK(rx.errors(DatagramError::truncated) == 1);
  CHECK(rx.received() == 0);
}

TEST_CASE("binding a port already taken fails with its reason and errno") {
  UdpPort a;
  REQUIRE(a.open(loopback()).ok());
  UdpConfig c = loopback();
  c.local.port = a.local_port();
  UdpPort b;
  const auto r = b.open(c);
  CHECK(r.error == DatagramError::bind_failed);
  CHECK(r.sys_errno == EADDRINUSE);
  CHECK_FALSE(b.is_open());
  CHECK(b.errors(DatagramError::bind_failed) == 1);
}

TEST_CASE("calls on a closed port fail as not open") {
  UdpPort p;
  std::uint8_t b = 0;
  CHECK(p.send(&b, 1).error == DatagramError::not_open);
  CHECK(p.receive(&b, 1).error == DatagramError::not_open);
  CHECK(p.errors(DatagramError::not_open) == 2);
}

TEST_CASE("an oversized send is refused as too big") {
  UdpPort rx;
  REQUIRE(rx.open(loopback()).ok());
  UdpPort tx;
  REQUIRE(tx.open(loopback(rx.local_port())).ok());
  std::vector<std::uint8_t> huge(70000, 1);
  const auto r = tx.send(huge.data(), huge.size());
  CHECK(r.error == DatagramError::too_big);
  CHECK(tx.errors(DatagramError::too_big) == 1);
}
