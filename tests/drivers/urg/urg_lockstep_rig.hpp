#pragma once
// The URG driver and its emulator in lockstep on a virtual clock, no thread:
// each tick advances the clock by kTick, steps the emulator, then the driver
// (step(0): a zero read timeout), then takes the published scans.
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

#include "drivers/urg/urg_driver.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

namespace urg_lockstep {

inline constexpr hal::TimeNs kTick = hal::kNsPerMs;
inline constexpr hal::TimeNs kStart = 10 * hal::kNsPerS;
inline constexpr const char* kPath = "/dev/sim/urg";

// Range of step s in scan k: a slowly changing wall, error codes at a few steps.
inline std::uint16_t range_of(std::uint64_t k, std::size_t s) {
  if (s == 100) return 0;
  if (s == 101) return 18;
  return static_cast<std::uint16_t>(500 + s * 5 + (k * 7 + s) % 13);
}

// What a test keeps of a scan (a msg::LaserScan is 8 kB).
struct Record {
  hal::TimeNs stamp_ns = 0;
  hal::TimeNs arrival_ns = 0;
  std::uint64_t sequence = 0;
  std::uint32_t sensor_time_ms = 0;
  std::uint16_t count = 0;
  std::uint64_t raw_hash = 0;  // FNV-1a over the raw values
  bool operator==(const Record&) const = default;
};

inline std::uint64_t fnv(const std::uint16_t* v, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h = (h ^ (v[i] & 0xFFu)) * 1099511628211ull;
    h = (h ^ (v[i] >> 8)) * 1099511628211ull;
  }
  return h;
}

// The hash the scan of emulator index k must have (steps first..last of range_of).
inline std::uint64_t expected_hash(std::uint64_t k, std::uint16_t first, std::uint16_t last) {
  std::vector<std::uint16_t> v;
  for (std::size_t s = first; s <= last; ++s) v.push_back(range_of(k, s));
  return fnv(v.data(), v.size());
}

inline drivers::urg::UrgDriverConfig driver_config() {
  drivers::urg::UrgDriverConfig c;  // the vehicle's timeouts: virtual time need not be generous
  c.path = kPath;
  return c;
}

struct Lockstep {
  hal::VirtualClock clock{kStart};
  hal::sim::SerialLink link{clock, kPath};  // USB CDC-ACM: no baud-rate pacing
  hal::SpscRing<msg::LaserScan> ring{16};
  hal::sim::UrgEmulator emu{hal::sim::UrgEmulatorConfig{}, [](std::uint64_t k, std::uint16_t* v, std::size_t n) {
                              for (std::size_t s = 0; s < n; ++s) v[s] = range_of(k, s);
                            }};
  drivers::urg::UrgDriver driver{link.host(), clock, driver_config(), ring};
  std::vector<Record> scans;
  std::uint64_t ticks = 0;

  Lockstep() {
    REQUIRE(emu.attach(link.device(), clock.now()) == 0);
    scans.reserve(4096);
  }
  void advance() {
    clock.advance_by(kTick);
    ++ticks;
    emu.step(clock.now());
  }
  void collect() {
    msg::LaserScan s;
    while (ring.try_pop(s)) {
      scans.push_back(Record{s.stamp_ns, s.arrival_ns, s.sequence, s.sensor_time_ms, s.count, fnv(s.raw.data(), s.count)});
    }
  }
  void tick() {
    advance();
    driver.step(0);
    collect();
  }
  void run_for(hal::TimeNs d) {
    const hal::TimeNs end = clock.now() + d;
    while (clock.now() < end) tick();
  }
};

}  // namespace urg_lockstep
