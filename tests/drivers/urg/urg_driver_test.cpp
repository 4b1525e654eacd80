// The URG driver against the SCIP emulator through a real pseudo-terminal.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "drivers/urg/urg_driver.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"

using namespace drivers::urg;
using hal::sim::UrgEmulator;

namespace {

// Range of step s in scan k: a slowly changing wall, error codes at a few steps.
std::uint16_t range_of(std::uint64_t k, std::size_t s) {
  if (s == 100) return 0;   // no echo
  if (s == 101) return 18;  // strong reflector
  if (s == 600) return 7000;  // beyond DMAX (clipped by nothing: the emulator passes it)
  return static_cast<std::uint16_t>(500 + s * 5 + (k % 10));
}

struct Rig {
  std::string link = "/tmp/mav_urg_test_" + std::to_string(::getpid());
  hal::posix::MonotonicClock clock;
  hal::posix::PosixSerialPort port;
  hal::SpscRing<msg::LaserScan> ring{64};
  std::unique_ptr<UrgEmulator> emu;
  std::unique_ptr<UrgDriver> driver;

  explicit Rig(std::function<void(hal::sim::UrgEmulatorConfig&)> tweak = {}, std::size_t ring_capacity = 64)
      : ring(ring_capacity) {
    hal::sim::UrgEmulatorConfig ec;
    ec.link_path = link;
    if (tweak) tweak(ec);
    emu = std::make_unique<UrgEmulator>(ec, [](std::uint64_t k, std::uint16_t* v, std::size_t n) {
      for (std::size_t s = 0; s < n; ++s) v[s] = range_of(k, s);
    });
  }
  void start(UrgDriverConfig dc = fast_config()) {
    REQUIRE(emu->start() == 0);
    dc.path = link;
    driver = std::make_unique<UrgDriver>(port, clock, dc, ring);
    driver->start();
  }
  static UrgDriverConfig fast_config() {
    UrgDriverConfig dc;
    // Generous: the test machine is shared and a thread may wait a while for a core.
    dc.reply_timeout = 400 * hal::kNsPerMs;
    dc.scan_timeout = 800 * hal::kNsPerMs;
    dc.reopen_period = 30 * hal::kNsPerMs;
    dc.model_retry_period = 100 * hal::kNsPerMs;
    dc.mirror_a = {44, 60};
    dc.mirror_b = {700, 725};
    return dc;
  }
  // Waits (polling, up to 5 s) until pred(status) holds.
  bool wait_for(const std::function<bool(const UrgStatus&)>& pred, int timeout_ms = 5000) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      if (pred(driver->status())) return true;
      msg::LaserScan s;
      while (ring.try_pop(s)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return pred(driver->status());
  }
  bool wait_scans(std::uint64_t more) {
    const std::uint64_t target = driver->status().scans + more;
    return wait_for([&](const UrgStatus& s) { return s.scans >= target; });
  }
  ~Rig() {
    if (driver) driver->stop();
    emu->stop();
  }
};

}  // namespace

TEST_CASE("the driver brings the scanner up and publishes scans in SI with error codes kept apart") {
  Rig rig;
  rig.start();
  // Two consecutive scans, taken from the ring as the estimator would.
  auto pop = [&](msg::LaserScan& out) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < end) {
      if (rig.ring.try_pop(out)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  };
  msg::LaserScan a;
  msg::LaserScan b;
  REQUIRE(pop(a));
  REQUIRE(pop(b));
  const UrgStatus st = rig.driver->status();
  CHECK(st.state == UrgState::streaming);
  CHECK(st.connects == 1u);
  CHECK(b.sequence == a.sequence + 1);
  CHECK(b.first_step == 44);
  REQUIRE(b.count == 682);
  CHECK(b.scan_period_ns == 100 * hal::kNsPerMs);
  CHECK(b.stamp_ns <= b.arrival_ns);
  CHECK(b.stamp_ns > a.stamp_ns);
  // Sensor clock advances by one revolution (the emulator's clock may be late, never early).
  CHECK(((b.sensor_time_ms - a.sensor_time_ms) & 0xFFFFFFu) >= 99u);

  const std::size_t front = 384 - 44;
  CHECK(b.angle_rad[front] == 0.0f);
  CHECK(b.angle_rad[front + 256] == Approx(M_PI / 2).epsilon(1e-6));   // step 640: 90 deg left
  CHECK(b.angle_rad[0] == Approx(-(384 - 44) * 2 * M_PI / 1024).epsilon(1e-6));
  // Values: the source's, in metres; the same scan index for every beam.
  const std::uint16_t k_mod = static_cast<std::uint16_t>(b.raw[front] - (500 + 384 * 5));
  REQUIRE(k_mod < 10);
  for (std::size_t i = 0; i < b.count; ++i) {
    const std::size_t step = 44 + i;
    const std::uint16_t want = step == 100 ? 0 : step == 101 ? 18 : step == 600 ? 7000
                                                                : static_cast<std::uint16_t>(500 + step * 5 + k_mod);
    REQUIRE(b.raw[i] == want);
    if (step == 100 || step == 101 || step == 600) {
      CHECK((b.flags[i] & msg::kBeamValid) == 0);
      CHECK(std::isnan(b.range_m[i]));
    } else {
      CHECK((b.flags[i] & msg::kBeamValid) != 0);
      CHECK(b.range_m[i] == Approx(want * 0.001).epsilon(1e-6));
    }
    CHECK(((b.flags[i] & msg::kBeamMirrorA) != 0) == (step >= 44 && step <= 60));
    CHECK(((b.flags[i] & msg::kBeamMirrorB) != 0) == (step >= 700 && step <= 725));
  }
  for (std::uint32_t e : st.codec_errors) CHECK(e == 0u);
}

TEST_CASE("a scanner that boots in SCIP 1.1 is switched to SCIP 2.0") {
  Rig rig([](hal::sim::UrgEmulatorConfig& c) { c.boots_in_scip11 = true; });
  rig.start();
  CHECK(rig.wait_scans(2));
  CHECK(rig.driver->status().connects == 1u);
}

TEST_CASE("corrupted line sums cost scans, are counted, and streaming goes on") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_scans(2));
  rig.emu->corrupt_sums(3);
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.codec_error(ScipError::bad_data_sum) >= 1; }));
  CHECK(rig.wait_scans(3));
  const UrgStatus st = rig.driver->status();
  CHECK(st.connects == 1u);  // no reconnect needed
  CHECK(rig.emu->scans_sent() > st.scans);
}

TEST_CASE("a truncated scan is dropped as a cut line and the next one decodes") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_scans(2));
  rig.emu->truncate_scans(2);
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.codec_error(ScipError::short_data_line) >= 1; }));
  CHECK(rig.wait_scans(3));
  CHECK(rig.driver->status().connects == 1u);
}

TEST_CASE("garbage on the line is counted and skipped") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_scans(2));
  rig.emu->inject_garbage(40);
  REQUIRE(rig.wait_for([](const UrgStatus& s) {
    return s.codec_error(ScipError::garbage) + s.codec_error(ScipError::line_too_long) >= 1;
  }));
  CHECK(rig.wait_scans(3));
  CHECK(rig.driver->status().connects == 1u);
}

TEST_CASE("a stalled scanner is detected and brought back") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_scans(2));
  rig.emu->stall_for(1500 * hal::kNsPerMs);
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.fault(UrgFault::scan_stall) >= 1; }));
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.connects >= 2 && s.state == UrgState::streaming; }));
  CHECK(rig.wait_scans(2));
}

TEST_CASE("a scanner that disappears and comes back is reopened and restarted") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_scans(2));
  rig.emu->disconnect_for(300 * hal::kNsPerMs);
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.fault(UrgFault::disconnected) >= 1; }));
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.connects >= 2 && s.state == UrgState::streaming; }));
  CHECK(rig.wait_scans(2));
  const UrgStatus st = rig.driver->status();
  CHECK(st.fault(UrgFault::open_failed) >= 1u);  // the path was gone for a while
  CHECK(st.fault(UrgFault::disconnected) == 1u);  // counted once, not again by a goodbye QT
  CHECK(rig.emu->power_ups() == 2u);
}

TEST_CASE("a device with other parameters is refused until it reports the right ones") {
  Rig rig;
  rig.emu->set_wrong_parameters(true);
  rig.start();
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.fault(UrgFault::wrong_model) >= 2; }));
  CHECK(rig.driver->status().scans == 0u);
  CHECK_FALSE(rig.emu->streaming());
  rig.emu->set_wrong_parameters(false);
  CHECK(rig.wait_scans(2));
}

TEST_CASE("a laser malfunction is reported and retried") {
  Rig rig;
  rig.emu->set_laser_malfunction(true);
  rig.start();
  REQUIRE(rig.wait_for([](const UrgStatus& s) {
    return s.fault(UrgFault::laser_malfunction) >= 1 && s.state == UrgState::laser_fault;
  }));
  CHECK(rig.driver->status().scans == 0u);
  rig.emu->set_laser_malfunction(false);
  CHECK(rig.wait_scans(2));
}

TEST_CASE("wrong replies during the handshake are counted and the handshake is retried") {
  Rig rig;
  rig.emu->wrong_replies(2);
  rig.start();
  REQUIRE(rig.wait_scans(2));
  const UrgStatus st = rig.driver->status();
  CHECK(st.fault(UrgFault::unexpected_reply) >= 1u);
  CHECK(st.fault(UrgFault::reply_timeout) >= 1u);
}

TEST_CASE("a hardware error status in the stream restarts the scanner") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_scans(2));
  rig.emu->hardware_error();
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.fault(UrgFault::hardware_error) >= 1; }));
  REQUIRE(rig.wait_for([](const UrgStatus& s) { return s.connects >= 2; }));
  CHECK(rig.wait_scans(2));
}

TEST_CASE("a full ring drops scans and counts them") {
  Rig rig({}, 2);
  rig.start();
  // Nobody pops: two scans fit, the rest are counted.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (rig.driver->status().fault(UrgFault::ring_full) < 2 && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const UrgStatus st = rig.driver->status();
  CHECK(st.fault(UrgFault::ring_full) >= 2u);
  CHECK(st.scans == 2u);
  CHECK(rig.ring.dropped() == st.fault(UrgFault::ring_full));
}

TEST_CASE("the driver thread stops within 100 ms, streaming or waiting for a device") {
  SECTION("streaming") {
    Rig rig;
    rig.start();
    REQUIRE(rig.wait_scans(2));
    const auto t0 = std::chrono::steady_clock::now();
    rig.driver->stop();
    const auto dt = std::chrono::steady_clock::now() - t0;
    CHECK(dt < std::chrono::milliseconds(100));
    CHECK(rig.driver->status().state == UrgState::stopped);
  }
  SECTION("no device") {
    hal::posix::MonotonicClock clock;
    hal::posix::PosixSerialPort port;
    hal::SpscRing<msg::LaserScan> ring(4);
    UrgDriverConfig dc;
    dc.path = "/nonexistent/ttyACM7";
    dc.reopen_period = 5 * hal::kNsPerS;  // asleep between attempts
    UrgDriver d(port, clock, dc, ring);
    d.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto t0 = std::chrono::steady_clock::now();
    d.stop();
    const auto dt = std::chrono::steady_clock::now() - t0;
    CHECK(dt < std::chrono::milliseconds(100));
    CHECK(d.status().fault(UrgFault::open_failed) >= 1u);
    CHECK(d.driver_status().last_errno == ENOENT);  // the system's reason, for the operator
  }
}

TEST_CASE("scan stamps follow a drifting sensor clock across its 24-bit wrap") {
  Rig rig([](hal::sim::UrgEmulatorConfig& c) {
    c.clock_start_ms = 0xFFFFFFu - 1500u;  // wraps 1.5 s after power-up
    c.clock_drift_ppm = 1000.0;            // sensor clock 1 ms/s fast
  });
  rig.start();
  std::vector<msg::LaserScan> scans;
  scans.reserve(80);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(6500);
  msg::LaserScan s;
  while (std::chrono::steady_clock::now() < end) {
    while (rig.ring.try_pop(s)) scans.push_back(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const UrgStatus st = rig.driver->status();
  REQUIRE(scans.size() > 40u);
  REQUIRE(scans.front().sensor_time_ms > 0xFFF000u);  // before the wrap ...
  REQUIRE(scans.back().sensor_time_ms < 0x100000u);   // ... and after it
  CHECK(st.fault(UrgFault::clock_jump) == 0u);
  // Sensor fast: the host-minus-sensor offset shrinks, about -1000 ppm.
  CHECK(st.clock_drift_ppm < -400.0);
  CHECK(st.clock_drift_ppm > -1600.0);
  // Each stamp lands near the host time at which the emulator took that
  // sensor timestamp (the transport delay's minimum is all that is left).
  const auto times = rig.emu->scan_times();
  std::size_t compared = 0;
  for (std::size_t i = 30; i < scans.size(); ++i) {
    for (const auto& [ms, host] : times) {
      if (ms != scans[i].sensor_time_ms) continue;
      CHECK(std::abs(scans[i].stamp_ns - host) < 15 * hal::kNsPerMs);
      ++compared;
      break;
    }
    if (i > 0) CHECK(scans[i].stamp_ns > scans[i - 1].stamp_ns);
  }
  CHECK(compared > 5u);
}
