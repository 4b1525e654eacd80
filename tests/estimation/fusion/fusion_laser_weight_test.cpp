// The laser against the camera (issue 17 part 4): the camera odometer's
// reported covariance is cautious (the real one reports 3 mm a frame where
// it errs by 0.2-0.4 mm), the laser's is honest scan by scan, so fused
// side by side as they report, the laser is weighed too strongly and camera
// + laser loses to the camera alone. While the camera is in use the laser's
// x-y sigma is inflated by FusionConfig::laser_xy_inflation_with_camera;
// without the camera the laser keeps its own model.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include "estimation/fusion/fusion_core.hpp"
#include "tests/estimation/fusion/fusion_scenario.hpp"

using namespace fusion_test;
using estimation::fusion::FusionConfig;
using estimation::fusion::FusionCore;
using estimation::fusion::OdometryInput;
using estimation::fusion::Source;

namespace {

constexpr TimeNs kDuration = 60 * kSec;
// The ratio the replays measured (docs/fusion.md); off by default since the
// hardware-in-the-loop tracker-lost row flew worse with it.
constexpr double kDefault = 2.5;

// RMS horizontal error after the first 2 s.
double rms_horizontal_error(const std::vector<Record>& rs) {
  double sum = 0.0;
  int n = 0;
  for (const Record& r : rs) {
    if (r.now < 2 * kSec) continue;
    const double e = horizontal_error(r);
    sum += e * e;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

// The ellipse flight without the tracker, with a camera that reports 2 mm a
// frame (plus the fusion's 1 mm floor) and errs by 0.3 mm, and a laser
// whose increments have the error structure of the real odometer's: each
// scan's pose is the keyframe's (a random walk, 3 mm a keyframe, one every
// 5 scans) plus the match's own error (4 mm, white), so one increment's
// error is minus the next's in part, and each reports its honest size scan
// by scan (about 6 mm once the fusion's 5 mm floor is added). Over seconds
// the camera is the better source, as on DS1-DS4.
std::vector<Record> fly(bool camera, bool laser, double inflation) {
  using namespace estimation::fusion;
  Options o;
  o.tracker = false;
  o.ground_camera = camera;
  o.camera_sigma = 0.0003;
  o.faults.push_back({Fault::laser_unplugged, 0, kDuration + kSec});  // no scans: the increments below
  o.configure = [inflation, laser](FusionConfig& c) {
    c.laser_xy_inflation_with_camera = inflation;
    c.enabled[static_cast<std::size_t>(Source::laser)] = laser;
  };
  FusionCore core(config(o));
  const Truth s0 = truth(0);
  core.initialise(0, s0.p, s0.yaw, s0.v);
  std::vector<Delivery> d = deliveries(o, kDuration);
  if (laser) {
    std::mt19937 rng(11);
    std::normal_distribution<double> n01(0.0, 1.0);
    Eigen::Vector2d keyframe_error = Eigen::Vector2d::Zero(), previous_error = Eigen::Vector2d::Zero();
    int order = 1'000'000;
    for (TimeNs t = 100 * kMs; t <= kDuration; t += 100 * kMs) {
      const int scan = static_cast<int>(t / (100 * kMs));
      if (scan % 5 == 0) keyframe_error += Eigen::Vector2d(0.003 * n01(rng), 0.003 * n01(rng));
      const Eigen::Vector2d error = keyframe_error + Eigen::Vector2d(0.004 * n01(rng), 0.004 * n01(rng));
      const Truth a = truth(t - 100 * kMs), b = truth(t);
      const double c = std::cos(a.yaw), sn = std::sin(a.yaw);
      const Eigen::Vector2d dw = (b.p - a.p).head<2>();
      const Eigen::Vector2d e = error - previous_error;  // in the level body frame at the increment's start
      previous_error = error;
      OdometryInput in;
      in.t = t;
      in.t_prev = t - 100 * kMs;
      in.valid = scan > 1;
      in.restart = scan == 1;
      in.dx = c * dw.x() + sn * dw.y() + e.x();
      in.dy = -sn * dw.x() + c * dw.y() + e.y();
      in.dyaw = std::remainder(b.yaw - a.yaw, 2 * kPi) + 0.002 * n01(rng);
      in.covariance = Eigen::Vector3d(0.003 * 0.003, 0.003 * 0.003, 0.001 * 0.001).asDiagonal();
      FusionCore* target = &core;
      d.push_back({t + 60 * kMs, order++, [target, in](Sink&) { target->push_laser(in); }});
    }
    std::stable_sort(d.begin(), d.end(), [](const Delivery& x, const Delivery& y) {
      return x.arrival != y.arrival ? x.arrival < y.arrival : x.order < y.order;
    });
  }
  std::vector<Record> out;
  CoreSink sink(core);
  std::size_t next = 0;
  for (TimeNs now = 10 * kMs; now <= kDuration; now += 10 * kMs) {
    while (next < d.size() && d[next].arrival <= now) d[next++].push(sink);
    out.push_back({now, core.step(now), truth(now)});
  }
  return out;
}

}  // namespace

TEST_CASE("camera + laser is no worse than a camera whose model is cautious", "[fusion][core][laser]") {
  const double camera_alone = rms_horizontal_error(fly(true, false, kDefault));
  const double laser_alone = rms_horizontal_error(fly(false, true, kDefault));
  const double both = rms_horizontal_error(fly(true, true, kDefault));
  // The laser as it reports itself pulls the camera's better track towards
  // its own (without the fix: what DS1, DS2 and DS4 showed).
  const double both_uninflated = rms_horizontal_error(fly(true, true, 1.0));
  INFO("camera alone " << camera_alone << " m, laser alone " << laser_alone << " m, camera + laser " << both
                       << " m, uninflated " << both_uninflated << " m");
  CHECK(camera_alone < laser_alone);
  CHECK(both <= camera_alone * 1.02);
  CHECK(both < both_uninflated);
  CHECK(both_uninflated > camera_alone * 1.02);
}

TEST_CASE("without the camera the laser keeps its own model", "[fusion][core][laser]") {
  const std::vector<Record> a = fly(false, true, kDefault), b = fly(false, true, 1.0);
  REQUIRE(a.size() == b.size());
  REQUIRE(a.back().est.sources[static_cast<std::size_t>(Source::laser)].used > 500);
  for (std::size_t i = 0; i < a.size(); ++i) REQUIRE(a[i].est.position == b[i].est.position);
}
