// The real URG driver against its emulator in lockstep on a virtual clock:
// no thread, no pty, no real time (urg_lockstep_rig.hpp).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <memory>

#include "tests/drivers/urg/urg_lockstep_rig.hpp"

using namespace drivers::urg;
using namespace urg_lockstep;

TEST_CASE("in lockstep the URG driver streams scans at 10 Hz stamped when the emulator measured them") {
  Lockstep r;
  r.run_for(5 * hal::kNsPerS);
  // The driver never moved the clock itself: every nanosecond came from a tick.
  CHECK(r.clock.now() == kStart + static_cast<hal::TimeNs>(r.ticks) * kTick);

  const UrgStatus st = r.driver.status();
  CHECK(st.state == UrgState::streaming);
  CHECK(st.connects == 1);
  // Handshake in a few ticks, then one scan every 100 ms.
  REQUIRE(r.scans.size() >= 48);
  CHECK(r.scans.size() <= 50);
  CHECK(r.emu.scans_sent() == r.scans.size());

  const auto measured = r.emu.scan_times();  // (sensor ms, time the emulator took it)
  REQUIRE(measured.size() == r.scans.size());
  for (std::size_t i = 0; i < r.scans.size(); ++i) {
    const Record& s = r.scans[i];
    CHECK(s.sequence == i);
    CHECK(s.count == 725 - 44 + 1);
    CHECK(s.raw_hash == expected_hash(i, 44, 725));
    CHECK(s.sensor_time_ms == measured[i].first);
    // The sensor clock ticks in whole milliseconds: the mapped stamp lies within one of the truth.
    CHECK(std::llabs(s.stamp_ns - measured[i].second) <= hal::kNsPerMs);
    CHECK(s.stamp_ns <= s.arrival_ns);
    if (i > 0) CHECK(std::llabs(s.stamp_ns - r.scans[i - 1].stamp_ns - 100 * hal::kNsPerMs) <= hal::kNsPerMs);
  }

  const drivers::DriverStatus d = r.driver.driver_status();
  CHECK(d.driver == "urg");
  CHECK(d.state == "streaming");
  CHECK(d.connected);
  CHECK(d.connects == 1);
  CHECK(d.published == r.scans.size());
  CHECK(d.last_message_ns == r.scans.back().stamp_ns);
  CHECK(d.rate_hz == Approx(10.0).margin(0.5));
  CHECK(d.total_faults() == 0);
  CHECK(d.total_codec_errors() == 0);
}

TEST_CASE("in lockstep the URG driver recovers when the scanner is unplugged and plugged back") {
  Lockstep r;
  r.run_for(hal::kNsPerS);
  const std::size_t before = r.scans.size();
  REQUIRE(before >= 8);
  const hal::TimeNs unplugged_at = r.clock.now() + kTick;  // the emulator acts on its next step
  r.emu.disconnect_for(500 * hal::kNsPerMs);
  r.run_for(3 * hal::kNsPerS);

  const UrgStatus st = r.driver.status();
  CHECK(st.state == UrgState::streaming);
  CHECK(st.connects == 2);
  CHECK(st.fault(UrgFault::disconnected) >= 1);
  CHECK(st.fault(UrgFault::open_failed) >= 4);  // tried every 100 ms while it was away
  CHECK(st.fault(UrgFault::open_failed) <= 6);
  CHECK(r.emu.power_ups() == 2);

  // One gap, then 10 Hz again from a power-cycled sensor clock.
  const hal::TimeNs plugged_at = unplugged_at + 500 * hal::kNsPerMs;
  REQUIRE(r.scans.size() > before + 20);
  const Record& first_after = r.scans[before];
  CHECK(first_after.arrival_ns > plugged_at);
  // Reopen within one reopen period, a handshake of a few ticks, the first revolution.
  CHECK(first_after.arrival_ns - plugged_at <= 100 * hal::kNsPerMs + 20 * hal::kNsPerMs + 100 * hal::kNsPerMs);
  const auto measured = r.emu.scan_times();
  REQUIRE(measured.size() == r.scans.size());
  for (std::size_t i = before + 1; i < r.scans.size(); ++i) {
    CHECK(std::llabs(r.scans[i].stamp_ns - r.scans[i - 1].stamp_ns - 100 * hal::kNsPerMs) <= hal::kNsPerMs);
    CHECK(std::llabs(r.scans[i].stamp_ns - measured[i].second) <= hal::kNsPerMs);
  }
  const drivers::DriverStatus d = r.driver.driver_status();
  CHECK(d.connects == 2);
  CHECK(d.fault("disconnected") == st.fault(UrgFault::disconnected));
}

TEST_CASE("in lockstep a stalled URG is given up after scan_timeout and streams again once it answers") {
  Lockstep r;
  r.run_for(hal::kNsPerS);
  r.emu.stall_for(hal::kNsPerS);
  r.run_for(3 * hal::kNsPerS);
  const UrgStatus st = r.driver.status();
  CHECK(st.fault(UrgFault::scan_stall) == 1);
  CHECK(st.connects >= 2);
  CHECK(st.state == UrgState::streaming);
  // Scans again for most of the last second.
  const hal::TimeNs last_second = r.clock.now() - hal::kNsPerS;
  CHECK(std::count_if(r.scans.begin(), r.scans.end(), [&](const Record& s) { return s.arrival_ns > last_second; }) >= 9);
}

namespace {
struct Outcome {
  std::vector<Record> scans;
  UrgStatus status;
};

// A run with every kind of byte-level fault and an unplug, all at fixed times.
Outcome faulty_run() {
  auto r = std::make_unique<Lockstep>();
  r->run_for(700 * hal::kNsPerMs);
  r->emu.corrupt_sums(3);
  r->run_for(300 * hal::kNsPerMs);
  r->emu.inject_garbage(40);
  r->run_for(300 * hal::kNsPerMs);
  r->emu.truncate_scans(1);
  r->run_for(300 * hal::kNsPerMs);
  r->emu.disconnect_for(350 * hal::kNsPerMs);
  r->run_for(hal::kNsPerS);
  r->emu.hardware_error();
  r->run_for(hal::kNsPerS);
  return {r->scans, r->driver.status()};
}
}  // namespace

TEST_CASE("two lockstep URG runs with the same faults give identical scans and counters") {
  const Outcome a = faulty_run();
  const Outcome b = faulty_run();
  REQUIRE(a.scans.size() > 20);
  std::uint32_t codec_errors = 0;
  for (const std::uint32_t n : a.status.codec_errors) codec_errors += n;
  CHECK(codec_errors >= 3);  // the faults were seen, not skipped
  CHECK(a.status.fault(UrgFault::hardware_error) == 1);
  CHECK(a.scans == b.scans);
  CHECK(a.status.faults == b.status.faults);
  CHECK(a.status.codec_errors == b.status.codec_errors);
  CHECK(a.status.connects == 3);  // after the unplug and after the hardware error
  CHECK(a.status.connects == b.status.connects);
}
