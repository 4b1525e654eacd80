// The replays score only where the estimate claimed to be valid, and say how
// long it did not: an estimate 9 m off while flagged invalid must not move the
// figures, and its time must be printed beside them.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "firmware/tools/fusion_replay_run.hpp"

namespace ft = firmware::tools;

namespace {
// 10 s still at (1, 2) with ground truth at 100 Hz; the odometer's outputs at
// 20 Hz 1 cm off in x, and 9 m off from 4 s to 6 s while it says invalid.
void still_hold(hal::replay::Dataset& d, std::vector<estimation::vo::OdometerOutput>& vo) {
  for (int i = 0; i <= 1000; ++i) {
    hal::replay::PoseSample g;
    g.t = static_cast<hal::TimeNs>(i) * 10'000'000;
    g.p = Eigen::Vector3d(1.0, 2.0, 1.0);
    d.groundtruth.push_back(g);
    d.attitude.push_back({g.t, 0.0, 0.0, 0.0});
  }
  for (int k = 0; k < 200; ++k) {
    estimation::vo::OdometerOutput out;
    out.t = static_cast<hal::TimeNs>(k) * 50'000'000;
    const bool lost = out.t >= 4'000'000'000 && out.t < 6'000'000'000;
    out.valid = !lost;
    out.x = lost ? 10.0 : 1.01;
    out.y = 2.0;
    out.z = 1.0;
    vo.push_back(out);
  }
}
}  // namespace

TEST_CASE("a replay scores only the time the estimate claimed valid and reports the rest", "[fusion_replay]") {
  hal::replay::Dataset d;
  std::vector<estimation::vo::OdometerOutput> vo;
  still_hold(d, vo);
  const ft::FusionReplayReport r = ft::odometer_report(d, vo);
  REQUIRE(r.estimate.size() == 200);
  REQUIRE(r.estimate_valid.size() == 200);
  // Scored over the valid time: 1 cm. Had the lost 2 s been scored: ATE 4 m, max 9 m.
  CHECK(r.ate_m == Approx(0.01).margin(1e-6));
  CHECK(r.max_error_m == Approx(0.01).margin(1e-6));
  CHECK(r.paper.x_cm == Approx(1.0).margin(1e-4));
  CHECK(r.paper.n == 160);
  CHECK(r.valid_fraction == Approx(0.8));
  // The invalid time beside it: 2 s of 10 s, in one span from 4 s.
  CHECK(r.invalid.invalid_s == Approx(2.0));
  CHECK(r.invalid.total_s == Approx(10.0));
  CHECK(r.invalid.invalid_percent() == Approx(20.0));
  CHECK(r.invalid.longest_invalid_s == Approx(2.0));
  CHECK(r.invalid.longest_invalid_from_s == Approx(4.0));
  const std::string table = ft::fusion_table({r});
  INFO(table);
  CHECK(table.find("errors scored over the time each estimate claimed valid") != std::string::npos);
  CHECK(table.find("  camera odometer (own)  invalid 2.00 s of 10.00 s (20.0 %), longest 2.00 s from 4.00 s") !=
        std::string::npos);
  const nlohmann::json j = ft::to_json(r);
  CHECK(j["invalid_time"]["invalid_s"].get<double>() == Approx(2.0));
  CHECK(j["invalid_time"]["longest_from_s"].get<double>() == Approx(4.0));
}

TEST_CASE("an estimate never claimed valid is not scored at all and all its time is reported", "[fusion_replay]") {
  hal::replay::Dataset d;
  std::vector<estimation::vo::OdometerOutput> vo;
  still_hold(d, vo);
  for (auto& out : vo) {
    out.valid = false;
    out.x = 30.0;
  }
  const ft::FusionReplayReport r = ft::odometer_report(d, vo);
  CHECK(r.ate_m == 0.0);
  CHECK(r.max_error_m == 0.0);
  CHECK(r.paper.n == 0);
  CHECK(r.invalid.invalid_percent() == Approx(100.0));
}
