#include "hal/triple_buffer.hpp"

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdint>
#include <thread>

namespace {

struct State {
  std::uint64_t seq = 0;
  double x = 0, y = 0, z = 0, yaw = 0;
  std::uint64_t check = 0;
};

State make_state(std::uint64_t seq) {
  const double v = static_cast<double>(seq);
  return State{seq, v, 2 * v, 3 * v, 4 * v, ~seq};
}

bool is_whole(const State& s) {
  const double v = static_cast<double>(s.seq);
  return s.x == v && s.y == 2 * v && s.z == 3 * v && s.yaw == 4 * v && s.check == ~s.seq;
}

}  // namespace

TEST_CASE("triple buffer reader sees the initial value before any write") {
  hal::TripleBuffer<int> buf(42);
  CHECK_FALSE(buf.has_new());
  CHECK(buf.read() == 42);
}

TEST_CASE("triple buffer reader gets the newest of several writes") {
  hal::TripleBuffer<int> buf(0);
  buf.write(1);
  buf.write(2);
  buf.write(3);
  CHECK(buf.has_new());
  CHECK(buf.read() == 3);
  CHECK_FALSE(buf.has_new());
  CHECK(buf.read() == 3);  // no new write: the same value again
  CHECK(buf.writes() == 3);
}

TEST_CASE("triple buffer writer can fill the back slot in place") {
  hal::TripleBuffer<State> buf;
  State& back = buf.back();
  back = make_state(9);
  buf.publish();
  CHECK(buf.read().seq == 9);
  CHECK(is_whole(buf.read()));
}

TEST_CASE("triple buffer never shows a torn or older value under two hammering threads", "[lockfree]") {
  constexpr std::uint64_t kWrites = 3'000'000;
  hal::TripleBuffer<State> buf(make_state(0));
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kWrites; ++i) buf.write(make_state(i));
    done.store(true);
  });
  std::uint64_t torn = 0, backwards = 0, reads = 0, last = 0;
  while (!done.load()) {
    const State& s = buf.read();
    if (!is_whole(s)) ++torn;
    if (s.seq < last) ++backwards;
    last = s.seq;
    ++reads;
  }
  writer.join();
  const State& final_state = buf.read();
  CHECK(torn == 0);
  CHECK(backwards == 0);
  CHECK(reads > 0);
  CHECK(final_state.seq == kWrites);  // the last write is never lost
  CHECK(is_whole(final_state));
}
