#include "hal/spsc_ring.hpp"

#include <catch2/catch.hpp>
#include <cstdint>
#include <thread>

namespace {

// A sample large enough to tear if the ring published a slot before it was written.
struct Sample {
  std::uint64_t seq = 0;
  std::uint64_t check = 0;
  double payload[6] = {};
};

Sample make_sample(std::uint64_t seq) {
  Sample s;
  s.seq = seq;
  s.check = seq * 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < 6; ++i) s.payload[i] = static_cast<double>(seq) + i;
  return s;
}

bool is_whole(const Sample& s) {
  if (s.check != s.seq * 0x9E3779B97F4A7C15ull) return false;
  for (int i = 0; i < 6; ++i)
    if (s.payload[i] != static_cast<double>(s.seq) + i) return false;
  return true;
}

}  // namespace

TEST_CASE("spsc ring rejects a capacity that is not a power of two") {
  CHECK_THROWS_AS(hal::SpscRing<int>(0), std::invalid_argument);
  CHECK_THROWS_AS(hal::SpscRing<int>(1), std::invalid_argument);
  CHECK_THROWS_AS(hal::SpscRing<int>(12), std::invalid_argument);
  CHECK_NOTHROW(hal::SpscRing<int>(16));
}

TEST_CASE("spsc ring returns items in push order and reports empty") {
  hal::SpscRing<int> ring(4);
  int out = -1;
  CHECK_FALSE(ring.try_pop(out));
  CHECK(ring.try_push(1));
  CHECK(ring.try_push(2));
  CHECK(ring.try_pop(out));
  CHECK(out == 1);
  CHECK(ring.try_pop(out));
  CHECK(out == 2);
  CHECK_FALSE(ring.try_pop(out));
}

TEST_CASE("spsc ring refuses a push when full and counts the drop") {
  hal::SpscRing<int> ring(4);
  for (int i = 0; i < 4; ++i) REQUIRE(ring.try_push(i));
  CHECK(ring.size_approx() == 4);
  CHECK_FALSE(ring.try_push(99));
  CHECK(ring.dropped() == 1);
  int out = -1;
  REQUIRE(ring.try_pop(out));
  CHECK(out == 0);  // the oldest survives; the refused newest is the one lost
  CHECK(ring.try_push(4));
  for (int expect = 1; expect <= 4; ++expect) {
    REQUIRE(ring.try_pop(out));
    CHECK(out == expect);
  }
}

TEST_CASE("spsc ring front peeks without consuming") {
  hal::SpscRing<int> ring(2);
  CHECK(ring.front() == nullptr);
  ring.try_push(7);
  REQUIRE(ring.front() != nullptr);
  CHECK(*ring.front() == 7);
  CHECK(ring.size_approx() == 1);
  ring.pop_front();
  CHECK(ring.front() == nullptr);
}

TEST_CASE("spsc ring indices wrap around many times without loss", "[lockfree]") {
  hal::SpscRing<std::uint32_t> ring(8);
  std::uint32_t next_out = 0;
  for (std::uint32_t i = 0; i < 100'000; ++i) {
    REQUIRE(ring.try_push(i));
    if (i % 3 != 0) {
      std::uint32_t v = 0;
      while (ring.try_pop(v)) REQUIRE(v == next_out++);
    }
  }
}

TEST_CASE("spsc ring carries millions of items between two threads in order, whole, without loss",
          "[lockfree]") {
  constexpr std::uint64_t kItems = 2'000'000;
  hal::SpscRing<Sample> ring(1024);
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems;) {
      if (ring.try_push(make_sample(i))) ++i;
      else std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t torn = 0;
  std::uint64_t out_of_order = 0;
  Sample s;
  while (expected < kItems) {
    if (!ring.try_pop(s)) {
      std::this_thread::yield();
      continue;
    }
    if (!is_whole(s)) ++torn;
    if (s.seq != expected) ++out_of_order;
    expected = s.seq + 1;
  }
  producer.join();
  CHECK(torn == 0);
  CHECK(out_of_order == 0);
  CHECK(ring.size_approx() == 0);
  // Refused pushes were retried, so the counter says how often the consumer fell behind,
  // but nothing was lost: every sequence number arrived exactly once, in order.
  CHECK(expected == kItems);
}
