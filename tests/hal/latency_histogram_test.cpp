#include "hal/latency_histogram.hpp"

#include <catch2/catch.hpp>

TEST_CASE("latency histogram of nothing reports zeros") {
  hal::LatencyHistogram h;
  CHECK(h.count() == 0);
  CHECK(h.percentile(0.5) == 0);
  CHECK(h.max() == 0);
}

TEST_CASE("latency histogram percentiles are within one sixteenth of the true value") {
  hal::LatencyHistogram h;
  for (hal::TimeNs v = 1; v <= 100'000; ++v) h.record(v * 1000);  // 1 us .. 100 ms
  CHECK(h.count() == 100'000);
  CHECK(h.min() == 1000);
  CHECK(h.max() == 100'000'000);
  CHECK(h.mean() == 50'000'500);
  for (double q : {0.01, 0.5, 0.9, 0.99, 0.999}) {
    const double truth = q * 100'000 * 1000;
    const auto got = static_cast<double>(h.percentile(q));
    CHECK(got >= truth);
    CHECK(got <= truth * (1.0 + 1.0 / 16));
  }
  CHECK(h.percentile(1.0) == h.max());
}

TEST_CASE("latency histogram keeps small values exact") {
  hal::LatencyHistogram h;
  for (int i = 0; i < 10; ++i) h.record(3);
  h.record(7);
  CHECK(h.percentile(0.5) == 3);
  CHECK(h.percentile(1.0) == 7);
}

TEST_CASE("latency histogram clamps negative values to zero and huge ones to the last bucket") {
  hal::LatencyHistogram h;
  h.record(-5);
  h.record(hal::TimeNs{1} << 60);
  CHECK(h.min() == 0);
  CHECK(h.max() == (hal::TimeNs{1} << 60));
  CHECK(h.percentile(1.0) == h.max());
}
