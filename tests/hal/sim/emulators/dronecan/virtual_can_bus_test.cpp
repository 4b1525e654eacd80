// The in-process CAN bus: delivery to others only, filters, stamps, a link
// that goes down, bounded queues, and waiting under both kinds of clock.
#include <catch2/catch.hpp>
#include <thread>

#include "hal/posix/monotonic_clock.hpp"
#include "hal/sim/emulators/dronecan/virtual_can_bus.hpp"
#include "hal/virtual_clock.hpp"
#include "tests/support/outcome.hpp"

using test_support::outcome;

namespace {
hal::CanFrame frame(std::uint32_t id, std::uint8_t b) {
  hal::CanFrame f;
  f.id = id;
  f.len = 1;
  f.data[0] = b;
  return f;
}
}  // namespace

TEST_CASE("a frame reaches every other open endpoint, stamped at send time, never its sender") {
  hal::VirtualClock clock(100);
  hal::sim::VirtualCanBus bus("vcan0", clock);
  auto a = bus.endpoint(), b = bus.endpoint(), c = bus.endpoint();
  CHECK(outcome(a->open("can0")) == "not found");
  REQUIRE(outcome(a->open("vcan0")) == "ok");
  REQUIRE(outcome(b->open("vcan0")) == "ok");
  // c stays closed.
  REQUIRE(outcome(a->send(frame(0x1234, 7), 0)) == "ok");
  clock.advance_by(50);
  hal::CanFrame out;
  CHECK(outcome(a->receive(out, 0)) == "nothing");
  REQUIRE(outcome(b->receive(out, 0)) == "ok");
  CHECK(out.id == 0x1234u);
  CHECK(out.data[0] == 7);
  CHECK(out.timestamp == 100);
  CHECK(outcome(c->receive(out, 0)) == "failed precondition");
  CHECK(outcome(c->send(frame(1, 1), 0)) == "failed precondition");
  CHECK(bus.frames_carried() == 1);
}

TEST_CASE("virtual bus filters pass only matching frames of the matching kind") {
  hal::VirtualClock clock;
  hal::sim::VirtualCanBus bus("vcan0", clock);
  auto a = bus.endpoint(), b = bus.endpoint();
  REQUIRE(outcome(a->open("vcan0")) == "ok");
  REQUIRE(outcome(b->open("vcan0")) == "ok");
  const hal::CanFilter f[] = {{0x100, 0xF00, true}};
  REQUIRE(outcome(b->set_filters(f)) == "ok");
  (void)a->send(frame(0x1FF, 1), 0);
  (void)a->send(frame(0x2FF, 2), 0);
  hal::CanFrame std_frame = frame(0x100, 3);
  std_frame.extended = false;
  (void)a->send(std_frame, 0);
  hal::CanFrame out;
  REQUIRE(outcome(b->receive(out, 0)) == "ok");
  CHECK(out.data[0] == 1);
  CHECK(outcome(b->receive(out, 0)) == "nothing");
}

TEST_CASE("a link that goes down fails every endpoint until it is reopened on the restored link") {
  hal::VirtualClock clock;
  hal::sim::VirtualCanBus bus("vcan0", clock);
  auto a = bus.endpoint(), b = bus.endpoint();
  REQUIRE(outcome(a->open("vcan0")) == "ok");
  REQUIRE(outcome(b->open("vcan0")) == "ok");
  (void)a->send(frame(1, 1), 0);
  bus.set_link_up(false);
  hal::CanFrame out;
  CHECK(outcome(b->receive(out, 0)) == "unavailable");
  CHECK(outcome(a->send(frame(1, 1), 0)) == "unavailable");
  CHECK(outcome(a->open("vcan0")) == "unavailable");
  bus.set_link_up(true);
  CHECK(outcome(b->receive(out, 0)) == "unavailable");  // still the old, failed session
  REQUIRE(outcome(a->open("vcan0")) == "ok");
  REQUIRE(outcome(b->open("vcan0")) == "ok");
  REQUIRE(outcome(a->send(frame(1, 9), 0)) == "ok");
  REQUIRE(outcome(b->receive(out, 0)) == "ok");
  CHECK(out.data[0] == 9);
}

TEST_CASE("a full receive queue drops the newest frame and counts it") {
  hal::VirtualClock clock;
  hal::sim::VirtualCanBus bus("vcan0", clock, 4);
  auto a = bus.endpoint(), b = bus.endpoint();
  REQUIRE(outcome(a->open("vcan0")) == "ok");
  REQUIRE(outcome(b->open("vcan0")) == "ok");
  for (std::uint8_t i = 0; i < 6; ++i) (void)a->send(frame(1, i), 0);
  CHECK(bus.frames_dropped() == 2);
  hal::CanFrame out;
  for (std::uint8_t i = 0; i < 4; ++i) {
    REQUIRE(outcome(b->receive(out, 0)) == "ok");
    CHECK(out.data[0] == i);
  }
}

TEST_CASE("under a virtual clock an empty receive moves time to its timeout (lockstep)") {
  hal::VirtualClock clock(1000);
  hal::sim::VirtualCanBus bus("vcan0", clock);
  auto a = bus.endpoint();
  REQUIRE(outcome(a->open("vcan0")) == "ok");
  hal::CanFrame out;
  CHECK(outcome(a->receive(out, 5 * hal::kNsPerMs)) == "nothing");
  CHECK(clock.now() == 1000 + 5 * hal::kNsPerMs);
}

TEST_CASE("under the real clock a receive waits for a frame sent by another thread") {
  hal::posix::MonotonicClock clock;
  hal::sim::VirtualCanBus bus("vcan0", clock);
  auto a = bus.endpoint(), b = bus.endpoint();
  REQUIRE(outcome(a->open("vcan0")) == "ok");
  REQUIRE(outcome(b->open("vcan0")) == "ok");
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    (void)a->send(frame(5, 5), 0);
  });
  hal::CanFrame out;
  const std::string e = outcome(b->receive(out, 5 * hal::kNsPerS));
  t.join();
  REQUIRE(e == "ok");
  CHECK(out.id == 5u);
}
