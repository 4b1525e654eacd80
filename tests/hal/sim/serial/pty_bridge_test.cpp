// The pty bridge between an in-process serial cable (SerialLink) and a
// driver's real tty: bytes both ways, none lost while the reader is slow,
// the device's bytes dropped (and counted) while nobody has the slave open,
// and the device vanishing and coming back behind the same link path.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "drivers/urg/urg_driver.hpp"
#include "hal/msg/laser_scan.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"
#include "hal/sim/serial/pty_bridge.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

using hal::SerialError;
using hal::sim::PtyBridge;
using hal::sim::SerialLink;

namespace {

constexpr const char* kDevice = "/dev/sim/ttyS0";

struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/mav-pty-bridge-XXXXXX";
    const char* p = mkdtemp(t);
    REQUIRE(p != nullptr);
    path = p;
  }
  ~TempDir() {
    ::unlink((path + "/dev").c_str());
    ::rmdir(path.c_str());
  }
};

bool exists(const std::string& p) {
  struct stat st{};
  return ::lstat(p.c_str(), &st) == 0;
}

// Reads from the driver's port until n bytes came or `steps` bridge steps passed.
std::vector<std::uint8_t> read_n(hal::posix::PosixSerialPort& port, PtyBridge& bridge, std::size_t n, int steps = 200) {
  std::vector<std::uint8_t> got;
  std::uint8_t b[4096];
  for (int i = 0; i < steps && got.size() < n; ++i) {
    bridge.step();
    const hal::SerialResult r = port.read(b, sizeof b, hal::kNsPerMs);
    got.insert(got.end(), b, b + r.bytes);
  }
  return got;
}

}  // namespace

TEST_CASE("the bridge carries bytes both ways between the driver's tty and the device's cable",
          "[hal][sim][serial]") {
  TempDir dir;
  hal::VirtualClock clock(0);
  SerialLink link(clock, kDevice, 0);
  PtyBridge bridge(link.host(), kDevice, 57600, dir.path + "/dev");
  REQUIRE(bridge.open() == 0);
  CHECK(link.host().is_open());
  REQUIRE(exists(dir.path + "/dev"));

  hal::posix::PosixSerialPort port;
  REQUIRE(port.open((dir.path + "/dev").c_str(), 57600).ok());
  const std::string poll = "VV\n";
  REQUIRE(port.write_all(reinterpret_cast<const std::uint8_t*>(poll.data()), poll.size(), hal::kNsPerS).ok());
  std::uint8_t b[64];
  long got = 0;
  for (int i = 0; i < 200 && got == 0; ++i) {
    bridge.step();
    got = link.device().read(b, sizeof b, 0);
    if (got == 0) ::usleep(1000);
  }
  REQUIRE(got == 3);
  CHECK(std::memcmp(b, poll.data(), 3) == 0);
  CHECK(bridge.peer_connected());
  CHECK(bridge.counters().peer_opens == 1);

  const std::uint8_t reply[] = {0x00, 0x0a, 0x0d, 0xff, 0x7f, 0x03};  // raw: no byte translated
  REQUIRE(link.device().write(reply, sizeof reply));
  const std::vector<std::uint8_t> in = read_n(port, bridge, sizeof reply);
  REQUIRE(in.size() == sizeof reply);
  CHECK(std::memcmp(in.data(), reply, sizeof reply) == 0);
  CHECK(bridge.counters().to_device == 3);
  CHECK(bridge.counters().to_pty == sizeof reply);
  CHECK(bridge.counters().dropped_no_reader == 0);
}

TEST_CASE("no byte is lost while the driver reads slowly or the device takes slowly", "[hal][sim][serial]") {
  TempDir dir;
  hal::VirtualClock clock(0);
  // Small buffers on both sides of the bridge, so that every one of them fills.
  SerialLink link(clock, kDevice, 0, 1024);
  PtyBridge bridge(link.host(), kDevice, 57600, dir.path + "/dev", 512);
  REQUIRE(bridge.open() == 0);
  hal::posix::PosixSerialPort port;
  REQUIRE(port.open((dir.path + "/dev").c_str(), 57600).ok());
  bridge.step();
  REQUIRE(bridge.peer_connected());

  // The device sends 300 kB (far more than the link, the bridge and the pty
  // hold together) byte by byte as the link takes them; the driver reads
  // nothing for the first 200 steps, then a little at each step.
  constexpr std::size_t kTotal = 300'000;
  auto pattern = [](std::size_t i) { return static_cast<std::uint8_t>((i * 7 + i / 251) & 0xff); };
  std::size_t sent = 0, received = 0;
  bool in_order = true;
  std::uint8_t b[256];
  for (int step = 0; step < 200000 && received < kTotal; ++step) {
    while (sent < kTotal) {
      const std::uint8_t v = pattern(sent);
      if (!link.device().write(&v, 1)) break;  // the link is full: this byte did not go
      ++sent;
    }
    bridge.step();
    if (step >= 200) {
      const hal::SerialResult r = port.read(b, sizeof b, 0);
      for (std::size_t k = 0; k < r.bytes; ++k) in_order = in_order && b[k] == pattern(received + k);
      received += r.bytes;
    }
  }
  CHECK(received == kTotal);
  CHECK(in_order);
  CHECK(bridge.counters().held_max == 512);  // the bridge's own buffer filled and emptied again
  CHECK(bridge.counters().dropped_no_reader == 0);
  CHECK(bridge.counters().to_pty == kTotal);

  // The other way: the driver writes 64 kB; the device reads 100 bytes a step.
  constexpr std::size_t kUp = 65536;
  std::vector<std::uint8_t> up(kUp);
  for (std::size_t i = 0; i < kUp; ++i) up[i] = pattern(i + 11);
  std::size_t written = 0, arrived = 0;
  in_order = true;
  for (int step = 0; step < 100000 && arrived < kUp; ++step) {
    if (written < kUp) {
      const hal::SerialResult w = port.write_all(up.data() + written, kUp - written, 0);
      written += w.bytes;
    }
    bridge.step();
    const long n = link.device().read(b, 100, 0);
    for (long k = 0; k < n; ++k) in_order = in_order && b[k] == up[arrived + static_cast<std::size_t>(k)];
    arrived += static_cast<std::size_t>(n > 0 ? n : 0);
  }
  CHECK(arrived == kUp);
  CHECK(in_order);
  CHECK(bridge.counters().to_device == kUp);
  CHECK(bridge.counters().errors == 0);  // (the link counts the test's refused 1-byte writes as lost: not looked at)
}

TEST_CASE("the device's bytes are dropped and counted while no process has the slave open", "[hal][sim][serial]") {
  TempDir dir;
  hal::VirtualClock clock(0);
  SerialLink link(clock, kDevice, 0);
  PtyBridge bridge(link.host(), kDevice, 57600, dir.path + "/dev");
  REQUIRE(bridge.open() == 0);
  const std::uint8_t stale[] = {'o', 'l', 'd'};
  REQUIRE(link.device().write(stale, sizeof stale));
  bridge.step();
  CHECK_FALSE(bridge.peer_connected());
  CHECK(bridge.counters().dropped_no_reader == 3);

  hal::posix::PosixSerialPort port;
  REQUIRE(port.open((dir.path + "/dev").c_str(), 57600).ok());
  const std::uint8_t fresh[] = {'n', 'e', 'w'};
  bridge.step();
  REQUIRE(link.device().write(fresh, sizeof fresh));
  const std::vector<std::uint8_t> in = read_n(port, bridge, 3);
  REQUIRE(in.size() == 3);
  CHECK(std::memcmp(in.data(), fresh, 3) == 0);  // nothing stale from before the driver opened
}

TEST_CASE("the device vanishing hangs the driver's tty up and its return brings a new one behind the same path",
          "[hal][sim][serial]") {
  TempDir dir;
  hal::VirtualClock clock(0);
  SerialLink link(clock, kDevice, 0);
  const std::string path = dir.path + "/dev";
  PtyBridge bridge(link.host(), kDevice, 57600, path);
  REQUIRE(bridge.open() == 0);
  hal::posix::PosixSerialPort port;
  REQUIRE(port.open(path.c_str(), 57600).ok());
  bridge.step();

  link.device().unplug();
  bridge.step();
  CHECK_FALSE(bridge.up());
  CHECK(bridge.counters().hang_ups == 1);
  CHECK_FALSE(exists(path));
  std::uint8_t b[16];
  CHECK(port.read(b, sizeof b, 10 * hal::kNsPerMs).error == SerialError::disconnected);
  port.close();
  CHECK_FALSE(port.open(path.c_str(), 57600).ok());

  bridge.step();  // still unplugged: stays down
  CHECK_FALSE(bridge.up());
  link.device().plug();
  bridge.step();
  REQUIRE(bridge.up());
  CHECK(bridge.counters().replugs == 1);
  REQUIRE(port.open(path.c_str(), 57600).ok());
  bridge.step();
  const std::uint8_t hi[] = {'h', 'i'};
  REQUIRE(link.device().write(hi, sizeof hi));
  const std::vector<std::uint8_t> in = read_n(port, bridge, 2);
  REQUIRE(in.size() == 2);
  CHECK(in[0] == 'h');

  // The world stops: the bridge closes, the driver's tty hangs up.
  bridge.close();
  CHECK(port.read(b, sizeof b, 10 * hal::kNsPerMs).error == SerialError::disconnected);
  CHECK_FALSE(exists(path));
}

// ---------------------------------------------------------------------------
// The real URG driver in this process on the pty, the world's URG emulator in
// lockstep on a virtual clock that follows real time in a thread of its own,
// as mav-sim-world runs it.

namespace {

class RealtimeUrgWorld {
 public:
  explicit RealtimeUrgWorld(const std::string& link_path)
      : link_(clock_, "/dev/sim/ttyACM0", 12'000'000),
        urg_(hal::sim::UrgEmulatorConfig{}, [](std::uint64_t, std::uint16_t* v, std::size_t n) {
          for (std::size_t i = 0; i < n; ++i) v[i] = 1234;  // every beam 1.234 m
        }),
        bridge_(link_.host(), "/dev/sim/ttyACM0", 12'000'000, link_path) {
    REQUIRE(urg_.attach(link_.device(), 0) == 0);
    REQUIRE(bridge_.open() == 0);
    thread_ = std::thread([this] { run(); });
  }
  ~RealtimeUrgWorld() {
    stop_.store(true);
    thread_.join();
    bridge_.close();  // the world stops: the device vanishes
  }
  const hal::sim::UrgEmulator& urg() const { return urg_; }

 private:
  void run() {
    hal::posix::MonotonicClock real;
    const hal::TimeNs t0 = real.now();
    hal::TimeNs next = t0;
    while (!stop_.load()) {
      next += hal::kNsPerMs;
      real.sleep_until(next);
      const hal::TimeNs now = real.now() - t0;
      clock_.advance_to(now);
      urg_.step(now);
      bridge_.step();
    }
  }

  hal::VirtualClock clock_{0};
  SerialLink link_;
  hal::sim::UrgEmulator urg_;
  PtyBridge bridge_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Polls until pred() or the deadline; true if pred() came true.
template <class Pred>
bool wait_for(Pred pred, double seconds) {
  hal::posix::MonotonicClock real;
  const hal::TimeNs end = real.now() + hal::from_seconds(seconds);
  while (real.now() < end) {
    if (pred()) return true;
    ::usleep(10'000);
  }
  return pred();
}

}  // namespace

TEST_CASE("the URG driver streams the world's scans through the bridge, sees the world stop and reconnects to a new one",
          "[hal][sim][serial][integration]") {
  TempDir dir;
  const std::string path = dir.path + "/dev";
  hal::posix::MonotonicClock clock;
  hal::posix::PosixSerialPort port;
  hal::SpscRing<msg::LaserScan> scans(8);
  drivers::urg::UrgDriverConfig cfg;
  cfg.path = path;
  drivers::urg::UrgDriver driver(port, clock, cfg, scans);
  msg::LaserScan scan;
  auto drain = [&] {
    while (scans.try_pop(scan)) {
    }
  };
  using drivers::urg::UrgState;

  auto world = std::make_unique<RealtimeUrgWorld>(path);
  driver.start();
  REQUIRE(wait_for([&] { drain(); return driver.status().scans >= 5; }, 5.0));
  CHECK(driver.status().state == UrgState::streaming);
  CHECK(driver.status().connects == 1);
  CHECK(driver.driver_status().connected);
  CHECK(scan.count == cfg.last_step - cfg.first_step + 1);
  CHECK(scan.range_m[scan.count / 2] == Approx(1.234f));

  world.reset();  // the world stops
  CHECK(wait_for([&] { drain(); return !driver.driver_status().connected; }, 2.0));
  CHECK(driver.status().fault(drivers::urg::UrgFault::disconnected) + driver.status().fault(drivers::urg::UrgFault::scan_stall) >= 1);
  const std::uint64_t before = driver.status().scans;
  ::usleep(300'000);
  drain();
  CHECK(driver.status().scans == before);  // nothing while no world runs

  world = std::make_unique<RealtimeUrgWorld>(path);  // a new world behind the same path
  REQUIRE(wait_for([&] { drain(); return driver.status().scans >= before + 5; }, 5.0));
  CHECK(driver.status().connects == 2);
  CHECK(driver.status().state == UrgState::streaming);
  CHECK(world->urg().power_ups() == 1);
  driver.stop();
}
