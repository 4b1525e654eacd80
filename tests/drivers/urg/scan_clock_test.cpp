#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdlib>

#include "drivers/urg/scan_clock.hpp"

using drivers::urg::ScanClock;

namespace {
// A sensor whose clock starts at start_ms and runs drift_ppm fast, sampled
// every 100 ms of host time; each reply arrives 1..(1+jitter) ms late.
struct Sensor {
  hal::TimeNs host0 = 5'000 * hal::kNsPerS;
  std::uint32_t start_ms = 0;
  double drift_ppm = 0.0;
  std::uint32_t seed = 1;
  std::uint32_t ms_at(hal::TimeNs host) const {
    const double elapsed = static_cast<double>(host - host0) * 1e-6 * (1.0 + drift_ppm * 1e-6);
    return (start_ms + static_cast<std::uint32_t>(elapsed)) & 0xFFFFFFu;
  }
  hal::TimeNs delay() {
    seed = seed * 1103515245u + 12345u;
    const hal::TimeNs jitter = static_cast<hal::TimeNs>((seed >> 8) % 8000u) * hal::kNsPerUs;  // 0..8 ms
    return hal::kNsPerMs + jitter;
  }
};
}  // namespace

TEST_CASE("scan stamps converge on the true measurement time despite jittery arrival") {
  Sensor sensor;
  sensor.drift_ppm = 0.0;
  ScanClock clock;
  hal::TimeNs worst = 0;
  for (int i = 0; i < 400; ++i) {
    const hal::TimeNs measured = sensor.host0 + i * 100 * hal::kNsPerMs;
    const std::uint32_t ms = sensor.ms_at(measured);
    const hal::TimeNs stamp = clock.map(ms, measured + sensor.delay());
    if (i >= 20) worst = std::max(worst, std::abs(stamp - measured));
  }
  // The sensor's 1 ms resolution, the unobservable 1 ms minimum delay, and 1 ms of estimation.
  CHECK(worst <= 3 * hal::kNsPerMs);
}

TEST_CASE("a drifting sensor clock is tracked with its drift estimated") {
  Sensor sensor;
  sensor.drift_ppm = -500.0;  // sensor slow by 0.5 ms/s: the host runs faster, so positive drift_ppm
  ScanClock clock;
  hal::TimeNs worst = 0;
  hal::TimeNs worst_naive = 0;
  hal::TimeNs first_offset = 0;
  for (int i = 0; i < 600; ++i) {
    const hal::TimeNs measured = sensor.host0 + i * 100 * hal::kNsPerMs;
    const std::uint32_t ms = sensor.ms_at(measured);
    const hal::TimeNs arrival = measured + sensor.delay();
    const hal::TimeNs stamp = clock.map(ms, arrival);
    if (i == 10) first_offset = clock.offset_ns();
    if (i >= 40) {
      worst = std::max(worst, std::abs(stamp - measured));
      // A constant offset learnt in the first second would be this far off.
      const hal::TimeNs naive = static_cast<hal::TimeNs>(ms) * hal::kNsPerMs + first_offset;
      worst_naive = std::max(worst_naive, std::abs(naive - measured));
    }
  }
  CHECK(clock.drift_ppm() == Approx(500.0).margin(60.0));
  CHECK(worst <= 3 * hal::kNsPerMs);
  CHECK(worst_naive > 20 * hal::kNsPerMs);  // the drift matters over a minute
}

TEST_CASE("the 24-bit sensor clock wraps without a jump in the stamps") {
  Sensor sensor;
  sensor.start_ms = 0xFFFFFFu - 3000u;  // wraps after 3 s
  ScanClock clock;
  hal::TimeNs prev = 0;
  for (int i = 0; i < 100; ++i) {
    const hal::TimeNs measured = sensor.host0 + i * 100 * hal::kNsPerMs;
    const hal::TimeNs stamp = clock.map(sensor.ms_at(measured), measured + sensor.delay());
    if (i > 0) {
      CHECK(stamp - prev > 95 * hal::kNsPerMs);
      CHECK(stamp - prev < 105 * hal::kNsPerMs);
    }
    prev = stamp;
  }
  CHECK(clock.wraps() == 1u);
  CHECK(clock.jumps() == 0u);
}

TEST_CASE("a sensor clock that goes back restarts the mapping") {
  ScanClock clock;
  const hal::TimeNs h = 100 * hal::kNsPerS;
  for (int i = 0; i < 30; ++i) clock.map(50'000u + static_cast<std::uint32_t>(i) * 100u, h + i * 100 * hal::kNsPerMs);
  // Power-cycled: clock restarts at 0 while host time goes on.
  const hal::TimeNs later = h + 3 * hal::kNsPerS + 2 * hal::kNsPerMs;
  const hal::TimeNs stamp = clock.map(0u, later);
  CHECK(clock.jumps() == 1u);
  CHECK(stamp == later);  // the only sample so far: offset = its arrival
}

TEST_CASE("a stamp is never later than the reply's arrival") {
  ScanClock clock;
  Sensor sensor;
  for (int i = 0; i < 50; ++i) {
    const hal::TimeNs measured = sensor.host0 + i * 100 * hal::kNsPerMs;
    const hal::TimeNs arrival = measured + sensor.delay();
    CHECK(clock.map(sensor.ms_at(measured), arrival) <= arrival);
  }
}
