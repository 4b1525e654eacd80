// The streams a rendered dataset gets beside the camera's: scan0, tracker0
// and baro0 from the ground truth, and their round trip through hal::replay.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "firmware/sim/sim_description.hpp"
#include "hal/replay/euroc.hpp"
#include "hal/replay/interpolation.hpp"
#include "hal/sim/laser/sensor_streams.hpp"
#include "tests/hal/replay/scratch_dir.hpp"

using namespace hal::sim::laser;
using hal::TimeNs;

namespace {

constexpr TimeNs kT0 = 1'000'000'000'000LL;

// A 200 Hz ground truth: an ellipse at 1.0-1.6 m, yawing, tilting a little.
std::vector<hal::replay::PoseSample> ellipse(double seconds) {
  std::vector<hal::replay::PoseSample> g;
  for (TimeNs t = kT0; t <= kT0 + hal::from_seconds(seconds); t += 5 * hal::kNsPerMs) {
    const double s = hal::to_seconds(t - kT0);
    const double a = 2 * 3.14159265358979 * s / 20.0;
    hal::replay::PoseSample p;
    p.t = t;
    p.p = {2.0 * std::cos(a), 1.2 * std::sin(a), 1.3 + 0.3 * std::sin(0.7 * s)};
    p.q = hal::replay::quaternion_from_rpy(0.05 * std::sin(1.3 * s), 0.06 * std::cos(0.9 * s), a + 1.57);
    g.push_back(p);
  }
  return g;
}

hal::replay::Dataset flight(double seconds) {
  hal::replay::Dataset d;
  d.camera.width = 752;
  d.camera.height = 480;
  d.camera.rate_hz = 20;
  d.camera.fu = d.camera.fv = 450;
  d.groundtruth = ellipse(seconds);
  for (TimeNs t = kT0; t <= d.groundtruth.back().t; t += 50 * hal::kNsPerMs) {
    d.frames.push_back({t, ""});
    d.attitude.push_back({t, 0, 0, 0});
    d.height.push_back({t, 1.3});
  }
  return d;
}

}  // namespace

TEST_CASE("sensor streams cover the frames at their rates") {
  hal::replay::Dataset d = flight(30);
  SensorStreamsSpec spec;
  spec.urg = firmware::sim::simulated_urg(firmware::builtin_vehicle());
  const auto r = add_sensor_streams(d, spec);
  REQUIRE(r.ok());
  const auto& rep = r.value();
  REQUIRE(d.laser.present);
  CHECK(d.laser.beams == 769);
  // 10 Hz from 23 ms after the first frame to the last frame (30 s).
  CHECK(d.scans.size() == 300);
  CHECK(d.scans.front().t == d.frames.front().t + 23 * hal::kNsPerMs);
  CHECK(d.scans[1].t - d.scans[0].t == 100 * hal::kNsPerMs);
  CHECK(rep.scans == 300);
  // The walls are within range, so most measured steps return; the mirrors nearly always do.
  CHECK(rep.measured_fraction > 0.8);
  CHECK(rep.mirror_readings > 300 * 66 * 0.95);
  // baro0 at 50 Hz over the same span.
  CHECK(d.baro.size() == 1501);
  CHECK(d.baro[1].t - d.baro[0].t == 20 * hal::kNsPerMs);
  // tracker0 at 10 Hz, less the lost and occluded ones.
  CHECK(rep.tracker.fixes == static_cast<int>(d.tracker.size()));
  CHECK(rep.tracker.fixes + rep.tracker.lost_packets + rep.tracker.occluded_fixes == 301);
}

TEST_CASE("tracker fixes carry 5 mm noise, arrive 60 to 100 ms late in order, and drop out but have no outliers") {
  const auto gt = ellipse(600);
  TrackerSpec spec;
  TrackerStats st;
  const auto fixes = render_tracker(gt, kT0, gt.back().t, spec, 5, &st);
  REQUIRE(fixes.size() > 5000);
  double sq = 0, worst = 0;
  TimeNs last_arrival = 0, longest_gap = 0;
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const auto& f = fixes[i];
    const auto p = hal::replay::pose_at(gt, f.t);
    REQUIRE(p);
    const Eigen::Vector3d e = f.p - p->p;
    sq += e.squaredNorm();
    worst = std::max(worst, e.cwiseAbs().maxCoeff());
    CHECK(f.sigma == 0.005);
    CHECK(f.arrival >= f.t + 60 * hal::kNsPerMs);
    CHECK(f.arrival <= std::max(f.t + 100 * hal::kNsPerMs, last_arrival));
    CHECK(f.arrival >= last_arrival);
    last_arrival = f.arrival;
    if (i > 0) longest_gap = std::max(longest_gap, f.t - fixes[i - 1].t);
  }
  const double sigma = std::sqrt(sq / (3.0 * static_cast<double>(fixes.size())));
  CHECK(sigma == Approx(0.005).epsilon(0.05));
  CHECK(worst < 6 * 0.005);  // Gaussian only: no outliers
  CHECK(st.mean_latency_s == Approx(0.080).margin(0.003));
  // About 3 occlusions a minute over 10 minutes, and 2 % lost.
  CHECK(st.occlusions >= 15);
  CHECK(st.occlusions <= 45);
  CHECK(longest_gap >= 300 * hal::kNsPerMs);
  CHECK(st.lost_packets == Approx(0.02 * 6000).margin(40));
}

TEST_CASE("pressure height is true z plus an arbitrary zero, a slow random walk and 3 cm noise") {
  const auto gt = ellipse(60);
  BaroSpec spec;
  // The white noise: differences of consecutive samples remove z's slow change and the walk.
  BaroStats st;
  const auto b = render_baro(gt, kT0, gt.back().t, spec, 9, &st);
  REQUIRE(b.size() == 3001);
  double sq = 0, mean = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double e = b[i].height - hal::replay::pose_at(gt, b[i].t)->p.z() - st.zero_offset;
    mean += e / static_cast<double>(b.size());
    if (i > 0) {
      const double e0 = b[i - 1].height - hal::replay::pose_at(gt, b[i - 1].t)->p.z() - st.zero_offset;
      sq += (e - e0) * (e - e0);
    }
  }
  CHECK(std::sqrt(sq / 3000.0 / 2.0) == Approx(0.03).epsilon(0.06));
  CHECK(std::abs(st.zero_offset) <= 1.0);
  CHECK(std::abs(mean) < 0.15);
  // The walk: over many seeds its value after a minute spreads by about 5 cm.
  double walk_sq = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    BaroStats s;
    render_baro(gt, kT0, gt.back().t, spec, seed, &s);
    walk_sq += s.final_bias * s.final_bias;
  }
  CHECK(std::sqrt(walk_sq / 60) == Approx(0.05).epsilon(0.3));
}

TEST_CASE("the same seed renders the same sensor streams and another seed different ones") {
  auto render = [](std::uint64_t seed) {
    hal::replay::Dataset d = flight(5);
    SensorStreamsSpec spec;
    spec.urg = firmware::sim::simulated_urg(firmware::builtin_vehicle());
    spec.seed = seed;
    REQUIRE(add_sensor_streams(d, spec).ok());
    return d;
  };
  const auto a = render(3), b = render(3), c = render(4);
  REQUIRE(a.scans.size() == b.scans.size());
  bool same = true;
  for (std::size_t k = 0; k < a.scans.size(); ++k) {
    for (std::size_t i = 0; i < a.scans[k].ranges.size(); ++i) {
      const float x = a.scans[k].ranges[i], y = b.scans[k].ranges[i];
      same &= (std::isnan(x) && std::isnan(y)) || x == y;
    }
  }
  CHECK(same);
  REQUIRE(a.tracker.size() == b.tracker.size());
  CHECK(a.tracker.back().p == b.tracker.back().p);
  CHECK(a.tracker.back().arrival == b.tracker.back().arrival);
  CHECK(a.baro.back().height == b.baro.back().height);
  CHECK(a.baro.back().height != c.baro.back().height);
  CHECK(a.scans[10].ranges[300] != c.scans[10].ranges[300]);
}

TEST_CASE("rendered scan0 tracker0 and baro0 round-trip through the EuRoC writer and reader") {
  hal::replay::Dataset d = flight(6);
  REQUIRE(add_sensor_streams(d, [] {
    SensorStreamsSpec s;
    s.urg = firmware::sim::simulated_urg(firmware::builtin_vehicle());
    return s;
  }()).ok());
  test_support::ScratchDir dir;
  REQUIRE(hal::replay::write_euroc(dir.path().string(), d, [](std::size_t, const std::string& path) {
            std::ofstream(path) << "png";
            return true;
          }).ok());
  const auto r = hal::replay::read_euroc(dir.path().string());
  REQUIRE(r.ok());
  const auto& e = r.value();
  REQUIRE(e.laser.present);
  CHECK(e.laser.T_BL.matrix() == d.laser.T_BL.matrix());
  CHECK(e.laser.angle_min == d.laser.angle_min);
  CHECK(e.laser.angle_increment == d.laser.angle_increment);
  REQUIRE(e.laser.mirror_count == 2);
  for (int k = 0; k < 2; ++k) {
    CHECK(e.laser.mirror[k].first_beam == d.laser.mirror[k].first_beam);
    CHECK(e.laser.mirror[k].last_beam == d.laser.mirror[k].last_beam);
    CHECK(e.laser.mirror[k].origin_B == d.laser.mirror[k].origin_B);  // shortest round-trip text: exact
    CHECK(e.laser.mirror[k].direction_B == d.laser.mirror[k].direction_B);
    CHECK(e.laser.mirror[k].range_offset == d.laser.mirror[k].range_offset);
  }
  REQUIRE(e.scans.size() == d.scans.size());
  double worst = 0;
  int returns_in = 0, returns_out = 0;
  for (std::size_t k = 0; k < e.scans.size(); ++k) {
    CHECK(e.scans[k].t == d.scans[k].t);
    for (std::size_t i = 0; i < 769; ++i) {
      const float x = d.scans[k].ranges[i], y = e.scans[k].ranges[i];
      returns_in += std::isfinite(x) ? 1 : 0;
      returns_out += std::isfinite(y) ? 1 : 0;
      if (std::isfinite(x) && std::isfinite(y)) worst = std::max(worst, std::abs(static_cast<double>(x - y)));
    }
  }
  CHECK(returns_in == returns_out);
  CHECK(worst <= 0.0005 + 1e-6);  // whole millimetres
  REQUIRE(e.tracker.size() == d.tracker.size());
  for (std::size_t k = 0; k < e.tracker.size(); ++k) {
    CHECK(e.tracker[k].t == d.tracker[k].t);
    CHECK(e.tracker[k].arrival == d.tracker[k].arrival);
    CHECK((e.tracker[k].p - d.tracker[k].p).norm() < 1e-8);
  }
  REQUIRE(e.baro.size() == d.baro.size());
  CHECK(e.baro.back().height == Approx(d.baro.back().height).margin(1e-8));
}
