#include "estimation/loop/estimation_loop.hpp"

#include <catch2/catch.hpp>

#include "tests/estimation/loop/loop_rig.hpp"

using namespace loop_test;

TEST_CASE("the control loop's buffer holds the fused estimate of every cycle", "[loop]") {
  auto rig = std::make_unique<Rig>(config(Options{}));
  double worst = 0;
  fly(*rig, Options{}, 10 * kSec, [&](const hal::Tick& t) {
    rig->loop.step(t);
    const msg::VehicleEstimate& e = rig->control.read();
    REQUIRE(e.stamp == t.now);
    if (t.now > 1 * kSec) {
      REQUIRE(e.position_valid);
      REQUIRE(e.height_valid);
      worst = std::max(worst, (e.position - truth(t.now).p).head<2>().norm());
    }
  });
  CHECK(worst < 0.04);
  const ef::FusedEstimate& health = rig->telemetry.read();
  CHECK(health.sources[static_cast<std::size_t>(ef::Source::laser)].active);
  CHECK(health.sources[static_cast<std::size_t>(ef::Source::ground_camera)].active);
  CHECK(rig->loop.counters().cycles == 1000);
  CHECK(rig->loop.counters().log_blocks_dropped == 0);
}

TEST_CASE("a replay of the estimator log reproduces every estimate bit for bit", "[loop][log]") {
  Options o;
  o.faults.push_back({Fault::camera_black, 4 * kSec, 6 * kSec});
  o.faults.push_back({Fault::tracker_outlier, 7 * kSec, 7 * kSec + 50 * kMs});
  o.faults.push_back({Fault::laser_unplugged, 8 * kSec, 9 * kSec});
  auto rig = std::make_unique<Rig>(config(o));
  std::vector<ef::FusedEstimate> flown;
  fly(*rig, o, 12 * kSec, [&](const hal::Tick& t) {
    rig->loop.step(t);
    flown.push_back(rig->telemetry.read());
  });
  rig->loop.flush_log();
  rig->collect();

  ef::FusionCore fresh(config(o));
  const el::ReplayResult r = el::replay_log(rig->bytes, fresh, true);
  CHECK(r.steps == flown.size());
  CHECK(r.estimates_checked == flown.size());
  CHECK(r.mismatches == 0);
  CHECK(r.reproduced());
  REQUIRE(r.estimates.size() == flown.size());
  for (std::size_t i = 0; i < flown.size(); ++i) {
    REQUIRE(r.estimates[i].position == flown[i].position);  // exact, not approximate
    REQUIRE(r.estimates[i].covariance == flown[i].covariance);
    REQUIRE(r.estimates[i].sources[0].reason == flown[i].sources[0].reason);
  }
}

TEST_CASE("a replay with another configuration is caught as not reproducing the flight", "[loop][log]") {
  auto rig = std::make_unique<Rig>(config(Options{}));
  fly(*rig, Options{}, 3 * kSec, [&](const hal::Tick& t) { rig->loop.step(t); });
  rig->loop.flush_log();
  rig->collect();
  ef::FusionConfig other = config(Options{});
  other.noise.accel_sigma *= 2.0;
  ef::FusionCore core(other);
  const el::ReplayResult r = el::replay_log(rig->bytes, core);
  CHECK(r.estimates_checked == 300);
  CHECK(r.mismatches > 0);
  CHECK_FALSE(r.reproduced());
}

TEST_CASE("a full log ring drops whole blocks, counts them, and never blocks the loop", "[loop][log]") {
  auto rig = std::make_unique<Rig>(config(Options{}));
  // Nobody drains the log ring: after 64 blocks every further one is dropped.
  const std::vector<Delivery> d = deliveries(Options{}, 10 * kSec);
  RingSink sink(*rig);
  std::size_t next = 0;
  for (TimeNs now = 10 * kMs; now <= 10 * kSec; now += 10 * kMs) {
    while (next < d.size() && d[next].arrival <= now) d[next++].push(sink);
    rig->loop.step({0, now, now});
  }
  // One block per 10 cycles (more when scans fill one sooner).
  CHECK(rig->loop.counters().log_blocks == 64);
  CHECK(rig->loop.counters().log_blocks_dropped > 0);
  CHECK(rig->loop.counters().cycles == 1000);
}

TEST_CASE("the loop forwards attitude, IMU and the fused height to the camera thread", "[loop][camera]") {
  auto rig = std::make_unique<Rig>(config(Options{}));
  hal::SpscRing<ef::AttitudeInput> att(512);
  hal::SpscRing<ef::ImuInput> imu(512);
  hal::SpscRing<ef::HeightInput> height(512);
  el::EstimationLoop loop(config(Options{}),
                          el::LoopSources{&rig->attitude, &rig->imu, &rig->baro, &rig->laser, &rig->camera, nullptr,
                                          &rig->tracker},
                          el::LoopOutputs{nullptr, nullptr, nullptr, &att, &imu, &height});
  const std::vector<Delivery> d = deliveries(Options{}, 2 * kSec);
  RingSink sink(*rig);
  const Truth s0 = truth(0);
  loop.initialise(0, s0.p, s0.yaw);
  std::size_t next = 0;
  for (TimeNs now = 10 * kMs; now <= 2 * kSec; now += 10 * kMs) {
    while (next < d.size() && d[next].arrival <= now) d[next++].push(sink);
    loop.step({0, now, now});
  }
  CHECK(att.size_approx() >= 195);  // 100 Hz for 2 s, less the last 2 ms of latency
  CHECK(imu.size_approx() >= 195);
  CHECK(height.size_approx() > 150);  // one per cycle once the height is valid
  ef::HeightInput h;
  REQUIRE(height.try_pop(h));
  CHECK(h.valid);
  CHECK(std::abs(h.height - truth(h.t).p.z()) < 0.1);
  CHECK(loop.counters().camera_forward_dropped == 0);
}

TEST_CASE("driver samples become fusion inputs with their units and times", "[loop]") {
  msg::LaserScan s;
  s.count = 3;
  s.stamp_ns = 1000;
  s.step_period_ns = 10;
  s.angle_rad = {};
  s.angle_rad[0] = -0.5f;
  s.angle_rad[1] = -0.25f;
  s.angle_rad[2] = 0.0f;
  s.range_m[0] = 1.0f;
  s.range_m[1] = std::numeric_limits<float>::quiet_NaN();
  s.range_m[2] = 2.0f;
  auto in = std::make_unique<ef::ScanInput>();
  el::to_fusion(s, *in);
  CHECK(in->t == 1010);  // the middle beam
  CHECK(in->count == 3);
  CHECK(in->angle_min == Approx(-0.5));
  CHECK(in->angle_increment == Approx(0.25));
  CHECK(std::isnan(in->ranges[1]));

  msg::RangeSample r;
  r.time = 5;
  r.range = 1.5f;
  r.validity = msg::RangeValidity::too_far;
  const ef::HeightInput h = el::to_fusion(r);
  CHECK_FALSE(h.valid);
  CHECK(h.detail == 3);

  ef::FusedEstimate e;
  e.t = 77;
  e.position = {1, 2, 3};
  e.height_above_floor = 3;
  e.position_valid = true;
  e.reset_count = 2;
  e.reset_delta = {0.1, 0, 0};
  const msg::VehicleEstimate v = el::to_control(e);
  CHECK(v.stamp == 77);
  CHECK(v.position == e.position);
  CHECK(v.height == 3);
  CHECK(v.position_valid);
  CHECK(v.reset_count == 2);
  CHECK(v.reset_delta.x() == 0.1);
}
