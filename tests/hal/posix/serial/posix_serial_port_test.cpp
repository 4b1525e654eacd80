#include <pthread.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>

#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/posix/serial/pty_pair.hpp"

using hal::SerialError;
using hal::posix::PosixSerialPort;
using hal::posix::PtyPair;

namespace {
constexpr hal::TimeNs kWait = 500 * hal::kNsPerMs;

// qemu-user (how the i686 tests run here) does not translate the termios2 and
// TIOCGEXCL ioctls and answers ENOSYS; the kernel itself supports them. Tests
// that need them say so and skip there.
bool emulated_without_tty_ioctls(int fd) {
  errno = 0;
  return hal::posix::get_tty_baud(fd) == 0 && errno == ENOSYS;
}

std::string unique_link(const char* tag) {
  return std::string("/tmp/mav_serial_test_") + tag + "_" + std::to_string(::getpid());
}
}  // namespace

TEST_CASE("bytes pass both ways unaltered through a raw pty, with no echo") {
  PtyPair pty;
  REQUIRE(pty.open() == 0);
  PosixSerialPort port;
  REQUIRE(port.open(pty.path().c_str(), 57600).ok());
  REQUIRE(port.is_open());

  std::array<std::uint8_t, 256> all{};
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint8_t>(i);  // incl. \r \n ^C ^S ^Q 0xFF
  REQUIRE(pty.write_all(all.data(), all.size(), kWait));
  std::array<std::uint8_t, 256> got{};
  std::size_t n = 0;
  while (n < got.size()) {
    const auto r = port.read(got.data() + n, got.size() - n, kWait);
    REQUIRE(r.ok());
    n += r.bytes;
  }
  CHECK(got == all);

  REQUIRE(port.write_all(all.data(), all.size(), kWait).ok());
  std::array<std::uint8_t, 256> back{};
  n = 0;
  while (n < back.size()) {
    const long r = pty.read_some(back.data() + n, back.size() - n, kWait);
    REQUIRE(r > 0);
    n += static_cast<std::size_t>(r);
  }
  CHECK(back == all);
  // Nothing echoed back towards the driver.
  std::uint8_t b = 0;
  CHECK(port.read(&b, 1, 20 * hal::kNsPerMs).error == SerialError::timeout);
}

TEST_CASE("a read with nothing to read times out after at least the timeout") {
  PtyPair pty;
  REQUIRE(pty.open() == 0);
  PosixSerialPort port;
  REQUIRE(port.open(pty.path().c_str(), 115200).ok());
  std::uint8_t b = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = port.read(&b, 1, 30 * hal::kNsPerMs);
  const auto dt = std::chrono::steady_clock::now() - t0;
  CHECK(r.error == SerialError::timeout);
  CHECK(r.bytes == 0);
  CHECK(dt >= std::chrono::milliseconds(29));
}

TEST_CASE("standard and non-standard baud rates are set on the tty") {
  PtyPair pty;
  REQUIRE(pty.open() == 0);
  PosixSerialPort port;
  REQUIRE(port.open(pty.path().c_str(), 57600).ok());
  termios tio{};
  REQUIRE(tcgetattr(port.fd(), &tio) == 0);
  CHECK(cfgetospeed(&tio) == B57600);
  if (emulated_without_tty_ioctls(port.fd())) {
    WARN("termios2 ioctls unavailable (qemu-user): non-standard rates not tested here");
    return;
  }
  CHECK(hal::posix::get_tty_baud(port.fd()) == 57600u);
  CHECK((tio.c_lflag & (ICANON | ECHO | ISIG)) == 0u);
  CHECK((tio.c_cflag & CSIZE) == CS8);
  CHECK((tio.c_cflag & (PARENB | CSTOPB)) == 0u);
  CHECK((tio.c_oflag & OPOST) == 0u);

  REQUIRE(port.open(pty.path().c_str(), 250000).ok());  // DMX-style rate: no B constant
  CHECK(hal::posix::get_tty_baud(port.fd()) == 250000u);
  CHECK(port.open(pty.path().c_str(), 0).error == SerialError::bad_baud);
}

TEST_CASE("the port is opened exclusively") {
  PtyPair pty;
  REQUIRE(pty.open() == 0);
  PosixSerialPort port;
  REQUIRE(port.open(pty.path().c_str(), 57600).ok());
  if (emulated_without_tty_ioctls(port.fd())) {
    WARN("TIOCGEXCL unavailable (qemu-user): exclusivity not tested here");
    return;
  }
  int excl = 0;
  REQUIRE(ioctl(port.fd(), TIOCGEXCL, &excl) == 0);
  CHECK(excl == 1);
  if (::geteuid() != 0) {  // root (CAP_SYS_ADMIN) may bypass TIOCEXCL
    PosixSerialPort second;
    const auto r = second.open(pty.path().c_str(), 57600);
    CHECK(r.error == SerialError::busy);
    CHECK(r.sys_errno == EBUSY);
  }
}

TEST_CASE("opening a path that does not exist fails with its errno") {
  PosixSerialPort port;
  const auto r = port.open("/nonexistent/ttyUSB9", 57600);
  CHECK(r.error == SerialError::open_failed);
  CHECK(r.sys_errno == ENOENT);
  CHECK_FALSE(port.is_open());
  std::uint8_t b = 0;
  CHECK(port.read(&b, 1, 0).error == SerialError::not_open);
  CHECK(port.write_all(&b, 1, 0).error == SerialError::not_open);
}

TEST_CASE("a device that hangs up is reported as disconnected, and reappears at its link") {
  const std::string link = unique_link("hup");
  PtyPair pty;
  REQUIRE(pty.open(link) == 0);
  PosixSerialPort port;
  REQUIRE(port.open(link.c_str(), 57600).ok());
  pty.hang_up();
  std::uint8_t b = 0;
  const auto r = port.read(&b, 1, kWait);
  CHECK(r.error == SerialError::disconnected);
  const std::uint8_t out[4] = {1, 2, 3, 4};
  CHECK(port.write_all(out, sizeof out, kWait).error == SerialError::disconnected);
  port.close();
  CHECK(port.open(link.c_str(), 57600).error == SerialError::open_failed);  // gone

  REQUIRE(pty.open(link) == 0);  // back, probably on another /dev/pts number
  REQUIRE(port.open(link.c_str(), 57600).ok());
  CHECK(pty.peer_connected());
  REQUIRE(pty.write_all(out, sizeof out, kWait));
  std::uint8_t in[4] = {};
  std::size_t n = 0;
  while (n < 4) {
    const auto rr = port.read(in + n, 4 - n, kWait);
    REQUIRE(rr.ok());
    n += rr.bytes;
  }
  CHECK(std::memcmp(in, out, 4) == 0);
}

namespace {
std::atomic<int> g_signals{0};
void on_signal(int) { g_signals.fetch_add(1); }
}  // namespace

TEST_CASE("a signal during a read does not end the read early") {
  {
    PtyPair probe_pty;
    REQUIRE(probe_pty.open() == 0);
    PosixSerialPort probe;
    REQUIRE(probe.open(probe_pty.path().c_str(), 57600).ok());
    if (emulated_without_tty_ioctls(probe.fd())) {
      WARN("qemu-user: its signal delivery during poll() aborts the process; EINTR not tested here");
      return;
    }
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;  // no SA_RESTART: poll() returns EINTR
  sigemptyset(&sa.sa_mask);
  struct sigaction old {};
  REQUIRE(sigaction(SIGUSR1, &sa, &old) == 0);

  PtyPair pty;
  REQUIRE(pty.open() == 0);
  PosixSerialPort port;
  REQUIRE(port.open(pty.path().c_str(), 57600).ok());
  const pthread_t reader = pthread_self();
  std::thread poker([&] {
    for (int i = 0; i < 5; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      pthread_kill(reader, SIGUSR1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const std::uint8_t x = 0x42;
    pty.write_all(&x, 1, kWait);
  });
  std::uint8_t b = 0;
  const auto r = port.read(&b, 1, 2 * kWait);
  poker.join();
  sigaction(SIGUSR1, &old, nullptr);
  CHECK(g_signals.load() >= 1);
  REQUIRE(r.ok());
  CHECK(b == 0x42);
}
