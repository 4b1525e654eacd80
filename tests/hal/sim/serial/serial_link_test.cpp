#include <catch2/catch.hpp>
#include <cerrno>
#include <cstring>

#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

using hal::SerialError;
using hal::sim::SerialLink;

namespace {
const std::uint8_t kHello[] = {'h', 'e', 'l', 'l', 'o'};
}

TEST_CASE("the host opens the link only by its path and while the device is plugged in") {
  hal::VirtualClock clock;
  SerialLink link(clock, "/dev/sim/tty0");
  CHECK(link.host().open("/dev/sim/other", 115200).error == SerialError::open_failed);
  CHECK(link.host().open("/dev/sim/tty0", 0).error == SerialError::bad_baud);
  link.device().unplug();
  const hal::SerialResult absent = link.host().open("/dev/sim/tty0", 115200);
  CHECK(absent.error == SerialError::open_failed);
  CHECK(absent.sys_errno == ENOENT);
  link.device().plug();
  CHECK(link.host().open("/dev/sim/tty0", 115200).ok());
  CHECK(link.host().is_open());
  std::uint8_t b[8];
  link.host().close();
  CHECK(link.host().read(b, sizeof b, 0).error == SerialError::not_open);
}

TEST_CASE("bytes cross the link both ways and a read with a timeout never waits") {
  hal::VirtualClock clock(1000);
  SerialLink link(clock, "/dev/sim/tty0");
  REQUIRE(link.host().open("/dev/sim/tty0", 115200).ok());
  std::uint8_t b[16];
  const hal::SerialResult empty = link.host().read(b, sizeof b, hal::kNsPerS);
  CHECK(empty.error == SerialError::timeout);
  CHECK(clock.now() == 1000);  // a timeout is a poll: time moved not at all
  REQUIRE(link.device().write(kHello, sizeof kHello));
  const hal::SerialResult r = link.host().read(b, sizeof b, 0);
  REQUIRE(r.ok());
  REQUIRE(r.bytes == 5);
  CHECK(std::memcmp(b, kHello, 5) == 0);
  REQUIRE(link.host().write_all(kHello, 3, 0).ok());
  CHECK(link.device().read(b, sizeof b, 0) == 3);
  CHECK(link.device().read(b, sizeof b, 0) == 0);
  CHECK(link.bytes_to_host() == 5);
  CHECK(link.bytes_to_device() == 3);
}

TEST_CASE("at a baud rate each byte arrives one byte time after the one before") {
  hal::VirtualClock clock(0);
  SerialLink link(clock, "/dev/sim/tty0", 10000);  // 10 bits a byte: 1 ms per byte
  REQUIRE(link.byte_time() == hal::kNsPerMs);
  REQUIRE(link.host().open("/dev/sim/tty0", 10000).ok());
  REQUIRE(link.device().write(kHello, sizeof kHello));
  std::uint8_t b[16];
  clock.advance_to(999'999);
  CHECK(link.host().read(b, sizeof b, 0).error == SerialError::timeout);
  clock.advance_to(hal::kNsPerMs);
  hal::SerialResult r = link.host().read(b, sizeof b, 0);
  REQUIRE(r.bytes == 1);
  CHECK(b[0] == 'h');
  // A second write queues behind the first: the line is busy until 5 ms.
  REQUIRE(link.device().write(kHello, 1));
  clock.advance_to(5 * hal::kNsPerMs);
  r = link.host().read(b, sizeof b, 0);
  CHECK(r.bytes == 4);
  clock.advance_to(6 * hal::kNsPerMs);
  r = link.host().read(b, sizeof b, 0);
  REQUIRE(r.bytes == 1);
  CHECK(b[0] == 'h');
}

TEST_CASE("unplugging loses what is in flight and the open port reports the loss until reopened") {
  hal::VirtualClock clock;
  SerialLink link(clock, "/dev/sim/tty0");
  REQUIRE(link.host().open("/dev/sim/tty0", 115200).ok());
  REQUIRE(link.device().write(kHello, sizeof kHello));
  link.device().unplug();
  CHECK_FALSE(link.device().plugged());
  std::uint8_t b[16];
  CHECK(link.host().read(b, sizeof b, 0).error == SerialError::disconnected);
  CHECK(link.host().write_all(kHello, 2, 0).error == SerialError::disconnected);
  CHECK(link.device().read(b, sizeof b, 0) == -1);
  CHECK_FALSE(link.device().write(kHello, 1));
  CHECK(link.host().open("/dev/sim/tty0", 115200).error == SerialError::open_failed);
  link.device().plug();
  REQUIRE(link.host().open("/dev/sim/tty0", 115200).ok());
  CHECK(link.host().read(b, sizeof b, 0).error == SerialError::timeout);  // the old bytes are gone
  CHECK(link.bytes_lost() == 5);
}

TEST_CASE("what a device sends while no host listens is lost, and a full line takes only what fits") {
  hal::VirtualClock clock;
  SerialLink link(clock, "/dev/sim/tty0", 0, 4);
  CHECK(link.device().write(kHello, sizeof kHello));  // nobody has the port open
  REQUIRE(link.host().open("/dev/sim/tty0", 115200).ok());
  std::uint8_t b[16];
  CHECK(link.host().read(b, sizeof b, 0).error == SerialError::timeout);
  CHECK_FALSE(link.device().write(kHello, sizeof kHello));  // 4 fit
  const hal::SerialResult w = link.host().write_all(kHello, sizeof kHello, 0);
  CHECK(w.error == SerialError::timeout);
  CHECK(w.bytes == 4);
  CHECK(link.host().read(b, sizeof b, 0).bytes == 4);
  link.host().discard_input();
  CHECK(link.device().read(b, sizeof b, 0) == 4);
}
