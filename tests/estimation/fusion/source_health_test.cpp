#include "estimation/fusion/source_health.hpp"

#include <catch2/catch.hpp>

using namespace estimation::fusion;

namespace {
constexpr TimeNs kMs = 1'000'000;
HealthConfig cfg() {
  HealthConfig c;
  c.timeout = 300 * kMs;
  c.holdoff = 1000 * kMs;
  c.bad_to_drop = 3;
  return c;
}
}  // namespace

TEST_CASE("a source is taken in at its first good sample", "[fusion][health]") {
  SourceHealth h(cfg(), true);
  CHECK(h.status().reason == OutReason::never_seen);
  CHECK(h.would_fuse());
  CHECK(h.on_tested(10 * kMs, 1.0, true));
  CHECK(h.active());
  CHECK(h.status().reason == OutReason::none);
}

TEST_CASE("one bad sample is not fused but does not take the source out", "[fusion][health]") {
  SourceHealth h(cfg(), true);
  h.on_tested(0, 1.0, true);
  CHECK_FALSE(h.on_tested(50 * kMs, 100.0, false));
  CHECK(h.active());
  CHECK(h.status().rejected == 1);
  CHECK(h.on_tested(100 * kMs, 1.0, true));
}

TEST_CASE("bad samples in a row take the source out with their reason", "[fusion][health]") {
  SourceHealth h(cfg(), true);
  h.on_tested(0, 1.0, true);
  h.on_invalid(50 * kMs, 4);
  h.on_invalid(100 * kMs, 4);
  CHECK(h.active());
  h.on_invalid(150 * kMs, 4);
  CHECK_FALSE(h.active());
  CHECK(h.status().reason == OutReason::reported_invalid);
  CHECK(h.status().detail == 4);
  CHECK(h.status().dropouts == 1);
  CHECK(h.status().invalid == 3);
}

TEST_CASE("a source comes back only after good samples for the whole hold-off", "[fusion][health]") {
  SourceHealth h(cfg(), true);
  h.on_tested(0, 1.0, true);
  for (int i = 1; i <= 3; ++i) h.on_tested(i * 50 * kMs, 99.0, false);
  REQUIRE(h.status().reason == OutReason::innovation);
  // Good again from 200 ms: watched, not fused, until 1200 ms.
  TimeNs t = 200 * kMs;
  for (; t < 1200 * kMs; t += 50 * kMs) {
    CHECK_FALSE(h.on_tested(t, 1.0, true));
    CHECK(h.status().reason == OutReason::holdoff);
  }
  h.on_tested(t, 1.0, true);  // the hold-off has passed with this one
  CHECK(h.active());
  CHECK(h.on_tested(t + 50 * kMs, 1.0, true));
}

TEST_CASE("a bad sample during the hold-off starts the hold-off again", "[fusion][health]") {
  SourceHealth h(cfg(), true);
  h.on_tested(0, 1.0, true);
  for (int i = 1; i <= 3; ++i) h.on_invalid(i * 50 * kMs, 3);
  h.on_tested(200 * kMs, 1.0, true);
  h.on_tested(900 * kMs, 1.0, true);
  h.on_invalid(1000 * kMs, 3);
  h.on_tested(1100 * kMs, 1.0, true);
  h.on_tested(1300 * kMs, 1.0, true);  // 1.3 s after the first good one, but only 0.2 s after the break
  CHECK_FALSE(h.active());
  h.on_tested(2100 * kMs, 1.0, true);
  CHECK(h.active());
}

TEST_CASE("a source whose samples stop is taken out by the timeout", "[fusion][health]") {
  SourceHealth h(cfg(), true);
  h.on_tested(0, 1.0, true);
  h.check_timeout(300 * kMs);
  CHECK(h.active());
  h.check_timeout(301 * kMs);
  CHECK_FALSE(h.active());
  CHECK(h.status().reason == OutReason::timeout);
}

TEST_CASE("a source whose samples only stopped is taken back at its first good sample, without the hold-off",
          "[fusion][health]") {
  // A tracker occlusion or a cable out: nothing the source said was wrong.
  SourceHealth h(cfg(), true);
  h.on_tested(0, 1.0, true);
  h.check_timeout(400 * kMs);
  REQUIRE(h.status().reason == OutReason::timeout);
  CHECK_FALSE(h.on_tested(900 * kMs, 1.0, true));  // tested while out, not fused
  CHECK(h.active());
  CHECK(h.status().reason == OutReason::none);
  CHECK(h.on_tested(950 * kMs, 1.0, true));  // fused from the next one on
  CHECK(h.status().dropouts == 1);
  // The same again: every timeout is an outage, none a probation.
  h.check_timeout(2000 * kMs);
  REQUIRE_FALSE(h.active());
  h.on_tested(2500 * kMs, 1.0, true);
  CHECK(h.active());
  CHECK(h.status().dropouts == 2);
}

TEST_CASE("a source with bad samples before or after its samples stopped still waits out the hold-off",
          "[fusion][health]") {
  SECTION("taken out for bad samples, then silent") {
    SourceHealth h(cfg(), true);
    h.on_tested(0, 1.0, true);
    for (int i = 1; i <= 3; ++i) h.on_tested(i * 50 * kMs, 99.0, false);
    REQUIRE(h.status().reason == OutReason::innovation);
    h.check_timeout(1000 * kMs);
    REQUIRE(h.status().reason == OutReason::timeout);
    h.on_tested(1100 * kMs, 1.0, true);
    CHECK_FALSE(h.active());
    CHECK(h.status().reason == OutReason::holdoff);
    h.on_tested(2100 * kMs, 1.0, true);
    CHECK(h.active());
  }
  SECTION("silent, then a bad sample on the way back") {
    SourceHealth h(cfg(), true);
    h.on_tested(0, 1.0, true);
    h.check_timeout(400 * kMs);
    REQUIRE(h.status().reason == OutReason::timeout);
    h.on_invalid(500 * kMs, 2);
    h.on_tested(550 * kMs, 1.0, true);
    CHECK_FALSE(h.active());
    CHECK(h.status().reason == OutReason::holdoff);
    h.on_tested(1550 * kMs, 1.0, true);
    CHECK(h.active());
  }
}

TEST_CASE("a source never seen is not timed out and a disabled one is never used", "[fusion][health]") {
  SourceHealth never(cfg(), true);
  never.check_timeout(10'000 * kMs);
  CHECK(never.status().reason == OutReason::never_seen);
  SourceHealth off(cfg(), false);
  CHECK_FALSE(off.would_fuse());
  CHECK_FALSE(off.on_tested(0, 1.0, true));
  CHECK(off.status().reason == OutReason::disabled);
}

TEST_CASE("the score follows the recent fraction of good samples", "[fusion][health]") {
  SourceHealth h(cfg(), true);
  for (int i = 0; i < 50; ++i) h.on_tested(i * kMs, 1.0, true);
  CHECK(h.status().score > 0.99);
  for (int i = 50; i < 100; ++i) h.on_invalid(i * kMs, 1);
  CHECK(h.status().score < 0.01);
}
