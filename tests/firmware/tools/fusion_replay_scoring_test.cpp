// The replays score only where the estimate claimed to be valid, and say how
// long it did not: an estimate 9 m off while flagged invalid must not move the
// figures, and its time must be printed beside them.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "firmware/tools/fusion_replay_run.hpp"

namespace ft = firmware::tools;
namespace ev = estimation::evaluation;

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

namespace {
// 20 s at 1 m/s along x, then (from 9 s) along y, level at 1 m; the IMU says
// it holds still; the tracker's fixes stop at 5 s. The fusion coasts on its
// velocity (x) after the fixes stop and flags its position invalid once the
// velocity's sigma grows (within its 3 s timeout), and then the truth turns:
// the invalid time holds metres of error.
hal::replay::Dataset turn_after_the_fixes() {
  hal::replay::Dataset d;
  d.root = "synthetic";
  const auto truth_at = [](double t) {
    return t < 9.0 ? Eigen::Vector3d(t, 1.0, 1.0) : Eigen::Vector3d(9.0, 1.0 + (t - 9.0), 1.0);
  };
  for (int i = 0; i <= 2000; ++i) {
    const double t = 0.01 * i;
    const hal::TimeNs ns = static_cast<hal::TimeNs>(i) * 10'000'000;
    hal::replay::PoseSample g;
    g.t = ns;
    g.p = truth_at(t);
    d.groundtruth.push_back(g);
    d.attitude.push_back({ns, 0.0, 0.0, 0.0});
    hal::replay::ImuSample imu;
    imu.t = ns;
    imu.accel = Eigen::Vector3d(0.0, 0.0, 9.81);
    d.imu.push_back(imu);
    if (i % 5 == 0) d.baro.push_back({ns, 1.0});
    if (i % 10 == 0 && t < 5.0) {
      hal::replay::TrackerFix f;
      f.t = ns;
      f.arrival = ns + 20'000'000;
      f.p = g.p;
      f.sigma = 0.01;
      d.tracker.push_back(f);
    }
  }
  return d;
}
}  // namespace

TEST_CASE("fusion_replay scores the fused estimate only while it claimed the position valid", "[fusion_replay]") {
  const hal::replay::Dataset d = turn_after_the_fixes();
  const auto r = ft::run_fusion_replay(d, {}, ft::FusionReplayOptions{});
  REQUIRE(r);
  const ft::FusionReplayReport& rep = r.value();
  REQUIRE(rep.estimate_valid.size() == rep.estimate.size());
  const ev::ValidPairs v = ev::valid_pairs(rep.estimate, rep.truth, rep.estimate_valid);
  INFO("valid " << v.estimate.size() << " of " << rep.estimate.size() << ", " << ev::valid_time_text(rep.invalid));
  REQUIRE(v.estimate.size() > 100);                 // the fixes' 5 s and some coasting
  REQUIRE(v.estimate.size() < rep.estimate.size());  // and then flagged invalid
  CHECK(rep.ate_m == Approx(ev::ate_rmse(v.estimate, v.truth, ev::Alignment::none)));
  const double ate_all = ev::ate_rmse(rep.estimate, rep.truth, ev::Alignment::none);
  INFO("ATE valid " << rep.ate_m << " m, all " << ate_all << " m, max " << rep.max_error_m << " m");
  CHECK(ate_all > 2.0);          // what scoring the invalid time gave
  CHECK(rep.ate_m < 0.5);        // over the valid time
  CHECK(rep.max_error_m < 1.0);  // the largest error too
  CHECK(rep.invalid.invalid_s > 10.0);
  CHECK(rep.invalid.longest_invalid_s > 10.0);
  CHECK(rep.invalid.invalid_s + 0.01 * static_cast<double>(v.estimate.size()) == Approx(rep.invalid.total_s).margin(0.02));
}
