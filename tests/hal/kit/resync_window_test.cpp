// The decoders' shared window: what it keeps, what a rejection gives back to
// be scanned again, how garbage is counted (bytes, and one run at a time).
#include <catch2/catch.hpp>
#include <string>

#include "hal/kit/resync_window.hpp"

using hal::kit::ResyncWindow;

namespace {
template <std::size_t N>
std::string candidate_text(const ResyncWindow<N>& w) {
  return std::string(reinterpret_cast<const char*>(w.candidate()), w.candidate_size());
}
template <std::size_t N>
void push_all(ResyncWindow<N>& w, const std::string& s) {
  for (char c : s) REQUIRE_FALSE(w.push(static_cast<std::uint8_t>(c)));
}
}  // namespace

TEST_CASE("a rejected candidate gives back every byte after its start, to be scanned again") {
  ResyncWindow<32> w;
  push_all(w, "<ab<cd");
  while (w.unscanned()) w.take();
  CHECK(candidate_text(w) == "<ab<cd");
  w.reject();
  CHECK(w.garbage_bytes() == 1);
  CHECK(w.candidate_size() == 0);
  CHECK(w.pending() == 5);  // "ab<cd" again
  std::string rescanned;
  while (w.unscanned()) rescanned += static_cast<char>(w.take());
  CHECK(rescanned == "ab<cd");
}

TEST_CASE("an accepted candidate is used up, and what came after it stays unscanned") {
  ResyncWindow<32> w;
  push_all(w, "<frame>next");
  for (int i = 0; i < 7; ++i) w.take();
  w.accept();
  CHECK(w.candidate_size() == 0);
  CHECK(w.pending() == 4);
  CHECK(w.garbage_bytes() == 0);
}

TEST_CASE("a run of garbage is one error however long, and a frame or a rejection ends or starts a run") {
  ResyncWindow<32> w;
  push_all(w, "xyz");
  int runs = 0;
  while (w.unscanned()) {
    w.take();
    if (w.skip()) ++runs;
  }
  CHECK(runs == 1);
  CHECK(w.garbage_bytes() == 3);
  // after a rejected frame the garbage that follows belongs to its error
  push_all(w, "<q");
  w.take();
  w.reject();
  w.take();
  CHECK_FALSE(w.skip());
  // a frame ends the run: the next garbage is a new error
  push_all(w, "<>");
  w.take();
  w.take();
  w.accept();
  push_all(w, "j");
  w.take();
  CHECK(w.skip());
  CHECK(w.garbage_bytes() == 6);
}

TEST_CASE("kept bytes move to the front when the end is reached, in order, and nothing is lost") {
  ResyncWindow<8> w;
  std::string out;
  // Each round: six bytes in, the first four a frame, the last two kept.
  for (int round = 0; round < 20; ++round) {
    for (int k = 0; k < 4; ++k) {
      REQUIRE_FALSE(w.push(static_cast<std::uint8_t>('a' + (round * 4 + k) % 26)));
      out += static_cast<char>(w.take());
    }
    w.accept();
  }
  std::string want;
  for (int i = 0; i < 80; ++i) want += static_cast<char>('a' + i % 26);
  CHECK(out == want);
  CHECK(w.garbage_bytes() == 0);
}

TEST_CASE("a window filled by one candidate drops its oldest byte as garbage and says so") {
  ResyncWindow<4> w;
  push_all(w, "abcd");
  while (w.unscanned()) w.take();
  CHECK(w.push('e'));  // the decoder restarts its state machine on this
  CHECK(w.garbage_bytes() == 1);
  CHECK(w.candidate_size() == 0);  // and scans what is left again, from the front
  std::string rescanned;
  while (w.unscanned()) rescanned += static_cast<char>(w.take());
  CHECK(rescanned == "bcde");
}

TEST_CASE("clear forgets the candidate, the unscanned bytes and the garbage run, not the garbage count") {
  ResyncWindow<16> w;
  push_all(w, "zz");
  w.take();
  CHECK(w.skip());
  w.clear();
  CHECK(w.pending() == 0);
  CHECK(w.candidate_size() == 0);
  CHECK(w.garbage_bytes() == 1);
  push_all(w, "y");
  w.take();
  CHECK(w.skip());  // a new run after clear
}
