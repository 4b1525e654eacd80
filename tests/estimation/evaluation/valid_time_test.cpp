// The time an estimate did not claim to be valid, and the pairs that are scored.
#include <catch2/catch.hpp>

#include "estimation/evaluation/metrics.hpp"
#include "estimation/evaluation/valid_time.hpp"

namespace ev = estimation::evaluation;

namespace {
// n samples every 10 ms at x = value(i), y = 0.
template <class F>
ev::Trajectory line(int n, F x) {
  ev::Trajectory t;
  for (int i = 0; i < n; ++i) t.push_back(ev::pose_from_xyz_rpy(i * 10'000'000LL, x(i), 0, 0, 0, 0, 0));
  return t;
}
}  // namespace

TEST_CASE("the invalid time is summed with its longest span and where it starts") {
  const ev::Trajectory s = line(10, [](int) { return 0.0; });
  // valid 0-1, invalid 2-3, valid 4, invalid 5-8, valid 9
  const std::vector<bool> valid{true, true, false, false, true, false, false, false, false, true};
  const ev::ValidTime v = ev::valid_time(s, valid);
  CHECK(v.samples == 10);
  CHECK(v.invalid_samples == 6);
  CHECK(v.total_s == Approx(0.10));
  CHECK(v.invalid_s == Approx(0.06));
  CHECK(v.invalid_percent() == Approx(60.0));
  CHECK(v.longest_invalid_s == Approx(0.04));
  CHECK(v.longest_invalid_from_s == Approx(0.05));
  CHECK(ev::valid_time_text(v) == "invalid 0.06 s of 0.10 s (60.0 %), longest 0.04 s from 0.05 s");
}

TEST_CASE("an estimate valid throughout has no invalid time and a short claim list counts the rest invalid") {
  const ev::Trajectory s = line(5, [](int) { return 0.0; });
  const ev::ValidTime all = ev::valid_time(s, std::vector<bool>(5, true));
  CHECK(all.invalid_s == 0.0);
  CHECK(all.invalid_samples == 0);
  CHECK(ev::valid_time_text(all) == "invalid 0.00 s of 0.05 s (0.0 %)");
  const ev::ValidTime short_list = ev::valid_time(s, {true, true});
  CHECK(short_list.invalid_samples == 3);
  CHECK(short_list.invalid_s == Approx(0.03));
}

TEST_CASE("only the pairs claimed valid are scored: a 9 m error while flagged invalid does not count") {
  const ev::Trajectory truth = line(100, [](int) { return 1.0; });
  // 1 cm off while valid; 9 m off during the 30 samples flagged invalid.
  const ev::Trajectory estimate = line(100, [](int i) { return i >= 40 && i < 70 ? 10.0 : 1.01; });
  std::vector<bool> valid(100, true);
  for (int i = 40; i < 70; ++i) valid[static_cast<std::size_t>(i)] = false;
  const ev::ValidPairs p = ev::valid_pairs(estimate, truth, valid);
  REQUIRE(p.estimate.size() == 70);
  REQUIRE(p.truth.size() == 70);
  CHECK(ev::ate_rmse(p.estimate, p.truth, ev::Alignment::none) == Approx(0.01).margin(1e-9));
  CHECK(ev::paper_errors(p.estimate, p.truth).x_cm == Approx(1.0).margin(1e-6));
  // All of it scored would be the 9 m error's share: what the replays printed before.
  CHECK(ev::ate_rmse(estimate, truth, ev::Alignment::none) > 4.0);
}
