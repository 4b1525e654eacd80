// The SocketCAN backend against a fake of the kernel's CAN layer: each system
// call step, timeouts, filters, timestamps, and an interface that goes down,
// vanishes and comes back.
#include <linux/can/error.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <thread>

#include "hal/posix/can/socket_can_bus.hpp"
#include "tests/hal/posix/can/fake_can_kernel.hpp"
#include "tests/support/outcome.hpp"

using test_support::outcome;
using hal::CanFrame;

namespace {

can_frame raw_frame(canid_t id, std::initializer_list<std::uint8_t> bytes) {
  can_frame f{};
  f.can_id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (auto b : bytes) f.data[i++] = b;
  return f;
}

CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = true) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (auto b : bytes) f.data[i++] = b;
  return f;
}

}  // namespace

TEST_CASE("opening fails with not_supported on a kernel without CAN, leaking no socket") {
  test_support::FakeCanKernel k;
  k.set_can_supported(false);
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  CHECK(outcome(bus.open("can0")) == "unavailable");
  CHECK_FALSE(bus.is_open());
  CHECK(k.open_sockets() == 0);
}

TEST_CASE("opening an unknown interface fails with no_such_interface and closes the socket") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  CHECK(outcome(bus.open("can7")) == "not found");
  CHECK(k.open_sockets() == 0);
  CHECK(outcome(bus.open("")) == "not found");
  CHECK(outcome(bus.open("a_name_longer_than_ifnamsiz")) == "not found");
  CHECK(outcome(bus.open("can0")) == "ok");
  CHECK(k.open_sockets() == 1);
  bus.close();
  CHECK(k.open_sockets() == 0);
}

TEST_CASE("a sent extended frame reaches the wire with CAN_EFF_FLAG, its id, length and bytes") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  REQUIRE(outcome(bus.send(frame(0x1801550A, {1, 2, 3, 0xC0}), 0)) == "ok");
  REQUIRE(outcome(bus.send(frame(0x123, {9}, false), 0)) == "ok");
  const auto tx = k.transmitted("can0");
  REQUIRE(tx.size() == 2);
  CHECK(tx[0].can_id == (0x1801550Au | CAN_EFF_FLAG));
  CHECK(tx[0].len == 4);
  CHECK(tx[0].data[0] == 1);
  CHECK(tx[0].data[3] == 0xC0);
  CHECK(tx[1].can_id == 0x123u);
  CHECK(tx[1].len == 1);
}

TEST_CASE("frames that cannot exist are refused before the kernel sees them") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  CHECK(outcome(bus.send(frame(1, {1}), 0)) == "failed precondition");
  REQUIRE(outcome(bus.open("can0")) == "ok");
  CanFrame f = frame(1, {1});
  f.len = 9;
  CHECK(outcome(bus.send(f, 0)) == "invalid argument");
  CHECK(outcome(bus.send(frame(0x800, {1}, false), 0)) == "invalid argument");
  CHECK(outcome(bus.send(frame(0x20000000, {1}), 0)) == "invalid argument");
  CHECK(k.transmitted("can0").empty());
}

TEST_CASE("a receive on an empty socket times out after one poll with the timeout in ms") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  CanFrame out;
  CHECK(outcome(bus.receive(out, 0)) == "nothing");
  CHECK(k.last_poll_timeout_ms() == 0);
  CHECK(outcome(bus.receive(out, 2 * hal::kNsPerMs + 1)) == "nothing");
  CHECK(k.last_poll_timeout_ms() == 3);  // rounded up, never shorter than asked
}

TEST_CASE("a received frame carries the kernel's receive time moved onto the monotonic clock") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  k.set_clocks(5 * hal::kNsPerS, 1'600'000'000 * hal::kNsPerS);
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  k.inject("can0", raw_frame(0x10AB | CAN_EFF_FLAG, {0xDE, 0xAD}));
  k.advance(7 * hal::kNsPerMs);  // read later than it arrived
  CanFrame out;
  REQUIRE(outcome(bus.receive(out, 0)) == "ok");
  CHECK(out.extended);
  CHECK_FALSE(out.remote);
  CHECK(out.id == 0x10ABu);
  CHECK(out.len == 2);
  CHECK(out.data[0] == 0xDE);
  CHECK(out.data[1] == 0xAD);
  CHECK(out.timestamp == 5 * hal::kNsPerS);
}

TEST_CASE("filters keep extended and standard ids apart and pass only matching frames") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  const hal::CanFilter only_341[] = {{0x015500, 0xFFFF00, true}};  // DroneCAN data type 341, any source
  REQUIRE(outcome(bus.set_filters(only_341)) == "ok");
  const auto raw = k.filters_of_last_socket();
  REQUIRE(raw.size() == 1);
  CHECK(raw[0].can_id == (0x015500u | CAN_EFF_FLAG));
  CHECK(raw[0].can_mask == (0xFFFF00u | CAN_EFF_FLAG | CAN_RTR_FLAG));

  k.inject("can0", raw_frame(0x1801550A | CAN_EFF_FLAG, {1}));  // passes
  k.inject("can0", raw_frame(0x18044401 | CAN_EFF_FLAG, {2}));  // other type
  k.inject("can0", raw_frame(0x500, {3}));                       // standard frame
  k.inject("can0", raw_frame(0x1001557F | CAN_EFF_FLAG, {4}));  // passes
  CanFrame out;
  REQUIRE(outcome(bus.receive(out, 0)) == "ok");
  CHECK(out.data[0] == 1);
  REQUIRE(outcome(bus.receive(out, 0)) == "ok");
  CHECK(out.data[0] == 4);
  CHECK(outcome(bus.receive(out, 0)) == "nothing");

  SECTION("an empty list accepts everything again") {
    REQUIRE(outcome(bus.set_filters({})) == "ok");
    k.inject("can0", raw_frame(0x500, {5}));
    REQUIRE(outcome(bus.receive(out, 0)) == "ok");
    CHECK(out.data[0] == 5);
    CHECK_FALSE(out.extended);
  }
  SECTION("more than kMaxFilters is refused") {
    std::vector<hal::CanFilter> many(hal::CanBus::kMaxFilters + 1);
    CHECK(outcome(bus.set_filters(many)) == "invalid argument");
  }
}

TEST_CASE("a full transmit queue (ENOBUFS) waits for room, then reports a timeout") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  k.set_tx_queue_full(true);
  CHECK(outcome(bus.send(frame(1, {1}), 4 * hal::kNsPerMs)) == "timeout");
  CHECK(k.last_poll_timeout_ms() == 4);
  k.set_tx_queue_full(false);
  CHECK(outcome(bus.send(frame(1, {1}), 0)) == "ok");
}

TEST_CASE("a receive with a timeout returns the frame another thread injects meanwhile") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  std::thread sender([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    k.inject("can0", raw_frame(0x42 | CAN_EFF_FLAG, {7}));
  });
  CanFrame out;
  const std::string e = outcome(bus.receive(out, 2 * hal::kNsPerS));
  sender.join();
  REQUIRE(e == "ok");
  CHECK(out.id == 0x42u);
}

TEST_CASE("an interface that goes down reports interface_down, and works again once up") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  k.set_interface_up("can0", false);
  CanFrame out;
  CHECK(outcome(bus.receive(out, 0)) == "unavailable");
  CHECK(bus.last_errno() == ENETDOWN);
  CHECK(outcome(bus.send(frame(1, {1}), 0)) == "unavailable");
  k.set_interface_up("can0", true);
  k.inject("can0", raw_frame(0x77 | CAN_EFF_FLAG, {1}));
  REQUIRE(outcome(bus.receive(out, 0)) == "ok");
  CHECK(out.id == 0x77u);
}

TEST_CASE("an interface that vanishes reports interface_down - reopening works when it is back") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  k.remove_interface("can0");
  CanFrame out;
  CHECK(outcome(bus.receive(out, hal::kNsPerMs)) == "unavailable");
  CHECK(bus.last_errno() == ENODEV);
  CHECK(outcome(bus.send(frame(1, {1}), 0)) == "unavailable");
  CHECK(outcome(bus.open("can0")) == "not found");
  k.add_interface("can0");
  REQUIRE(outcome(bus.open("can0")) == "ok");
  CHECK(k.open_sockets() == 1);
  REQUIRE(outcome(bus.send(frame(3, {3}), 0)) == "ok");
  CHECK(k.transmitted("can0").size() == 1);
}

TEST_CASE("two sockets on one interface hear each other's frames, not their own") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus a(k), b(k);
  REQUIRE(outcome(a.open("can0")) == "ok");
  REQUIRE(outcome(b.open("can0")) == "ok");
  REQUIRE(outcome(a.send(frame(0x99, {1}), 0)) == "ok");
  CanFrame out;
  CHECK(outcome(a.receive(out, 0)) == "nothing");
  REQUIRE(outcome(b.receive(out, 0)) == "ok");
  CHECK(out.id == 0x99u);
}

TEST_CASE("error frames are never handed out: the next data frame is returned instead") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  k.inject("can0", raw_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0}));
  k.inject("can0", raw_frame(0x55 | CAN_EFF_FLAG, {5}));
  CanFrame out;
  REQUIRE(outcome(bus.receive(out, 0)) == "ok");
  CHECK(out.id == 0x55u);
  k.inject("can0", raw_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0}));
  CHECK(outcome(bus.receive(out, 0)) == "nothing");
}

TEST_CASE("a failed call's error names the interface and the call with the errno text") {
  test_support::FakeCanKernel k;
  k.add_interface("can0");
  hal::posix::SocketCanBus bus(k);
  REQUIRE(outcome(bus.open("can0")) == "ok");
  k.set_interface_up("can0", false);
  CanFrame out;
  const hal::kit::Result<bool> r = bus.receive(out, 0);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().where() == "can0");
  CHECK(r.error().reason().find(std::strerror(ENETDOWN)) != std::string_view::npos);
  CHECK(bus.last_errno() == ENETDOWN);
  hal::posix::SocketCanBus other(k);
  const hal::kit::Status missing = other.open("can9");
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().view() == "can9: no such interface");
}
