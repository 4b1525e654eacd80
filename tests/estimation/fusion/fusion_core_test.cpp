// The fusion on a synthetic flight (fusion_scenario.hpp): accuracy with every
// source, and each fault of issue 6 with the bound the output must keep.
#include "estimation/fusion/fusion_core.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "tests/estimation/fusion/fusion_scenario.hpp"

using namespace fusion_test;
using estimation::fusion::OutReason;
using estimation::fusion::Source;

namespace {

const estimation::fusion::SourceStatus& status(const Record& r, Source s) {
  return r.est.sources[static_cast<std::size_t>(s)];
}

const Record& at(const std::vector<Record>& rs, TimeNs t) {
  for (const Record& r : rs)
    if (r.now >= t) return r;
  return rs.back();
}

double path_length(TimeNs to) {
  double l = 0;
  for (TimeNs t = 10 * kMs; t <= to; t += 10 * kMs) l += (truth(t).p - truth(t - 10 * kMs).p).norm();
  return l;
}

Options odometers_only() {
  Options o;
  o.tracker = false;
  return o;
}

Options with_fault(Options o, Fault::Kind k, TimeNs from = 10 * kSec, TimeNs to = 16 * kSec) {
  o.faults.push_back({k, from, to});
  return o;
}

}  // namespace

TEST_CASE("with every source the fused pose stays within a few centimetres of the truth", "[fusion][core]") {
  const auto rs = run(Options{}, 30 * kSec);
  CHECK(max_horizontal_error(rs, 1 * kSec, 31 * kSec) < 0.04);
  CHECK(max_height_error(rs, 1 * kSec, 31 * kSec) < 0.06);
  for (const Record& r : rs) {
    if (r.now < 1 * kSec) continue;
    REQUIRE(std::abs(std::remainder(r.est.yaw - r.truth.yaw, 2 * kPi)) < 1.5 * kDeg);
    REQUIRE(r.est.position_valid);
    REQUIRE(r.est.height_valid);
  }
  const Record& end = rs.back();
  for (Source s : {Source::ground_camera, Source::laser, Source::mirror_height, Source::baro, Source::tracker}) {
    INFO(estimation::fusion::to_string(s));
    CHECK(status(end, s).active);
    CHECK(status(end, s).used > 0);
  }
  CHECK(status(end, Source::rangefinder).reason == OutReason::disabled);
  CHECK(end.est.late_inputs == 0);
  CHECK(end.est.overflowed_inputs == 0);
}

TEST_CASE("without the tracker the two odometers keep the drift under one percent of the path", "[fusion][core]") {
  const auto rs = run(odometers_only(), 40 * kSec);
  const double err = max_horizontal_error(rs, 0, 41 * kSec);
  CHECK(err < 0.01 * path_length(40 * kSec));
  CHECK(rs.back().est.position_valid);
  // The estimate says it is less sure without an absolute source.
  CHECK(rs.back().est.position_sigma > 0.03);
}

TEST_CASE("the published estimate is predicted forward to the step time", "[fusion][core]") {
  const auto rs = run(Options{}, 10 * kSec);
  const Record& r = rs.back();
  CHECK(r.est.t == r.now);
  CHECK(r.est.t_filter == r.now - estimation::fusion::FusionConfig{}.lag);
  // At 0.5 m/s the lag alone would put a filter-time estimate 7 cm behind.
  CHECK(horizontal_error(r) < 0.03);
}

TEST_CASE("a black camera is dropped with its reason and taken back after the hold-off", "[fusion][core][fault]") {
  const auto rs = run(with_fault(odometers_only(), Fault::camera_black), 20 * kSec);
  const Record& during = at(rs, 13 * kSec);
  CHECK_FALSE(status(during, Source::ground_camera).active);
  CHECK(status(during, Source::ground_camera).reason == OutReason::reported_invalid);
  CHECK(status(during, Source::ground_camera).detail == 3);  // vo::NoMeasurementReason::image_too_dark
  CHECK(status(during, Source::laser).active);
  CHECK(during.est.position_valid);
  CHECK(max_horizontal_error(rs, 10 * kSec, 18 * kSec) < 0.10);
  CHECK(max_jump(rs, 9 * kSec, 19 * kSec) < 0.03);
  // Good again from 16 s; back after the one-second hold-off (and the lag).
  CHECK(status(at(rs, 16.6 * kSec), Source::ground_camera).reason == OutReason::holdoff);
  CHECK(status(at(rs, 17.5 * kSec), Source::ground_camera).active);
}

TEST_CASE("a floor without texture takes the camera out and the laser carries the position", "[fusion][core][fault]") {
  const auto rs = run(with_fault(odometers_only(), Fault::camera_textureless), 20 * kSec);
  const Record& during = at(rs, 13 * kSec);
  CHECK_FALSE(status(during, Source::ground_camera).active);
  CHECK(status(during, Source::ground_camera).detail == 4);  // vo::NoMeasurementReason::textureless
  CHECK(max_horizontal_error(rs, 10 * kSec, 18 * kSec) < 0.10);
  CHECK(max_jump(rs, 9 * kSec, 19 * kSec) < 0.03);
}

TEST_CASE("a camera odometer that reports valid but wrong motion is refused by the innovation test",
          "[fusion][core][fault]") {
  const auto rs = run(with_fault(odometers_only(), Fault::camera_wrong), 20 * kSec);
  const Record& during = at(rs, 13 * kSec);
  CHECK_FALSE(status(during, Source::ground_camera).active);
  CHECK(status(during, Source::ground_camera).reason == OutReason::innovation);
  CHECK(status(during, Source::ground_camera).rejected > 40);  // of 60 frames by then
  CHECK(max_horizontal_error(rs, 10 * kSec, 18 * kSec) < 0.10);
  CHECK(max_jump(rs, 9 * kSec, 19 * kSec) < 0.03);
}

TEST_CASE("an unplugged laser times out with its heights and the camera and baro carry on", "[fusion][core][fault]") {
  const auto rs = run(with_fault(odometers_only(), Fault::laser_unplugged), 20 * kSec);
  const Record& during = at(rs, 13 * kSec);
  CHECK(status(during, Source::laser).reason == OutReason::timeout);
  CHECK(status(during, Source::mirror_height).reason == OutReason::timeout);
  CHECK(status(during, Source::ground_camera).active);
  CHECK(status(during, Source::baro).active);
  CHECK(during.est.position_valid);
  CHECK(during.est.height_valid);
  CHECK(max_horizontal_error(rs, 10 * kSec, 18 * kSec) < 0.12);
  CHECK(max_height_error(rs, 10 * kSec, 18 * kSec) < 0.12);
  CHECK(max_jump(rs, 9 * kSec, 19 * kSec) < 0.03);
  CHECK(status(at(rs, 19 * kSec), Source::laser).active);
}

TEST_CASE("when the mirror heights vanish the baro holds the height", "[fusion][core][fault]") {
  const auto rs = run(with_fault(odometers_only(), Fault::heights_vanish), 20 * kSec);
  const Record& during = at(rs, 13 * kSec);
  CHECK_FALSE(status(during, Source::mirror_height).active);
  CHECK(status(during, Source::mirror_height).reason == OutReason::reported_invalid);
  CHECK(status(during, Source::mirror_height).detail == 1);  // laser::HeightReason::no_readings
  CHECK(status(during, Source::laser).active);
  CHECK(during.est.height_valid);
  CHECK(max_height_error(rs, 10 * kSec, 18 * kSec) < 0.15);
  CHECK(max_jump(rs, 9 * kSec, 19 * kSec) < 0.03);
}

TEST_CASE("a single tracker outlier is refused and moves nothing", "[fusion][core][fault]") {
  const auto rs = run(with_fault(Options{}, Fault::tracker_outlier, 12 * kSec, 12 * kSec + 50 * kMs), 18 * kSec);
  const Record& after = at(rs, 14 * kSec);
  CHECK(status(after, Source::tracker).active);
  CHECK(status(after, Source::tracker).rejected == 1);
  CHECK(after.est.reset_count == 0);
  CHECK(max_horizontal_error(rs, 11 * kSec, 18 * kSec) < 0.04);
  CHECK(max_jump(rs, 11 * kSec, 18 * kSec) < 0.03);
}

TEST_CASE("a tracker that comes back after an outage is taken back without a jump", "[fusion][core][fault]") {
  const auto rs = run(with_fault(Options{}, Fault::tracker_off, 8 * kSec, 18 * kSec), 25 * kSec);
  CHECK(status(at(rs, 13 * kSec), Source::tracker).reason == OutReason::timeout);
  CHECK(at(rs, 13 * kSec).est.position_valid);
  CHECK(status(at(rs, 21 * kSec), Source::tracker).active);
  CHECK(max_jump(rs, 7 * kSec, 25 * kSec) < 0.03);
  CHECK(max_horizontal_error(rs, 22 * kSec, 25 * kSec) < 0.04);
}

TEST_CASE("an estimate that starts a metre off is moved onto the tracker and the move is reported as a reset",
          "[fusion][core][fault]") {
  Options o;
  estimation::fusion::FusionCore core(config(o));
  const Truth s0 = truth(0);
  core.initialise(0, s0.p + Eigen::Vector3d(1.0, 0.0, 0.0), s0.yaw, s0.v);
  const auto d = deliveries(o, 5 * kSec);
  CoreSink sink(core);
  std::size_t next = 0;
  std::uint32_t resets = 0;
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  for (TimeNs now = 10 * kMs; now <= 5 * kSec; now += 10 * kMs) {
    while (next < d.size() && d[next].arrival <= now) d[next++].push(sink);
    const auto& e = core.step(now);
    if (e.reset_count != resets) {
      resets = e.reset_count;
      delta = e.reset_delta;
    }
  }
  CHECK(resets == 1);
  CHECK(delta.x() == Approx(-1.0).margin(0.05));
  CHECK((core.estimate().position - truth(5 * kSec).p).head<2>().norm() < 0.04);
}

TEST_CASE("a raised floor under the vehicle moves the height above it, reported as a reset, and the baro follows",
          "[fusion][core][fault]") {
  const auto rs = run(with_fault(odometers_only(), Fault::floor_raised, 10 * kSec, 30 * kSec), 20 * kSec);
  const Record& later = at(rs, 14 * kSec);
  CHECK(later.est.reset_count >= 1);
  CHECK(status(later, Source::mirror_height).active);
  CHECK(status(later, Source::baro).active);
  CHECK(later.est.height_valid);
  // Height above the tank top, not above the hold's floor.
  CHECK(std::abs(later.est.position.z() - (later.truth.p.z() - 0.4)) < 0.06);
  CHECK(max_horizontal_error(rs, 10 * kSec, 20 * kSec) < 0.10);
}

TEST_CASE("a filter that starts by itself takes its height from the first floor readings", "[fusion][core]") {
  const auto rs = run(odometers_only(), 5 * kSec, /*start_at_truth=*/false);
  CHECK(std::abs(rs.back().est.position.z() - rs.back().truth.p.z()) < 0.06);
  CHECK(rs.back().est.height_valid);
  CHECK(rs.back().est.sources[static_cast<std::size_t>(Source::mirror_height)].active);
}

TEST_CASE("without IMU samples the prediction falls back to constant velocity and stays bounded",
          "[fusion][core][fault]") {
  const auto rs = run(with_fault(odometers_only(), Fault::imu_off), 20 * kSec);
  CHECK_FALSE(at(rs, 13 * kSec).est.imu_ok);
  CHECK(at(rs, 18 * kSec).est.imu_ok);
  CHECK(max_horizontal_error(rs, 10 * kSec, 18 * kSec) < 0.15);
}

TEST_CASE("an IMU gap of a few frames (the autopilot link's lost replies) is bridged by the last sample",
          "[fusion][core][fault]") {
  // 150 ms without an IMU sample: the corrupted-CRC replies of issue 11's
  // autopilot-link row. The velocity stays known and the position valid.
  const auto rs = run(with_fault(Options{}, Fault::imu_off, 10 * kSec, 10 * kSec + 150 * kMs), 12 * kSec);
  double max_velocity_sigma = 0;
  bool valid = true;
  for (const Record& r : rs) {
    if (r.now < 9 * kSec) continue;
    const double vs = std::sqrt(0.5 * (r.est.covariance(3, 3) + r.est.covariance(4, 4)));
    max_velocity_sigma = std::max(max_velocity_sigma, vs);
    valid = valid && r.est.position_valid;
  }
  CHECK(max_velocity_sigma < 0.1);
  CHECK(valid);
  CHECK(max_horizontal_error(rs, 9 * kSec, 12 * kSec) < 0.05);
}

TEST_CASE("coasting on the IMU through a 1 s tracker occlusion keeps the position valid, its sigma honest",
          "[fusion][core][fault]") {
  // Neither odometer (a black floor and a laser that sees too little, as in
  // the middle of the simulated hold): the tracker alone, occluded for 1 s.
  Options o;
  o.ground_camera = false;
  o.laser = false;
  const auto rs = run(with_fault(o, Fault::tracker_off, 10 * kSec, 11 * kSec), 13 * kSec);
  bool valid = true;
  double worst_ratio = 0, max_sigma = 0;
  for (const Record& r : rs) {
    if (r.now < 10 * kSec || r.now > 11 * kSec) continue;
    valid = valid && r.est.position_valid;
    max_sigma = std::max(max_sigma, r.est.position_sigma);
    worst_ratio = std::max(worst_ratio, horizontal_error(r) / std::max(r.est.position_sigma, 1e-3));
  }
  CHECK(valid);               // the position is known to a few centimetres: not "lost"
  CHECK(max_sigma < 0.5);     // and not "degraded" (the failsafe lands at 0.5 m)
  CHECK(worst_ratio < 3.0);   // the sigma covers the error it claims to
  // The tracker back (after its hold-off, blended in): the sigma covers the
  // error all the way and comes down again.
  for (const Record& r : rs) {
    if (r.now < 11 * kSec) continue;
    CHECK(r.est.position_valid);
    CHECK(horizontal_error(r) <= 1.5 * r.est.position_sigma + 0.01);
  }
  CHECK(rs.back().est.position_sigma < 0.2);
}

TEST_CASE("a tracker back from an occlusion longer than its timeout brings the coasting sigma down",
          "[fusion][core][fault]") {
  // Issue 11's camera-black row, seed 4: no odometer, the tracker occluded
  // for 1.5 s (past its 1 s timeout). Its returning fixes pass the
  // innovation test; with the 0.5 s hold-off they were thrown away and the
  // sigma went on growing to the failsafe's degraded bound (here 0.22 m at
  // the return, 0.51 m 1 s later; with them 0.31 m at most).
  Options o;
  o.ground_camera = false;
  o.laser = false;
  const TimeNs back = 11500 * kMs;  // the first fix after the occlusion is measured here
  const auto rs = run(with_fault(o, Fault::tracker_off, 10 * kSec, back), 14 * kSec);
  REQUIRE(status(at(rs, back - 100 * kMs), Source::tracker).reason == OutReason::timeout);
  // 80 ms to arrive and the 150 ms lag: the fusion tests that fix about 0.25 s later.
  const Record& returned = at(rs, back + 250 * kMs);
  CHECK(status(returned, Source::tracker).active);
  const double sigma_back = returned.est.position_sigma;
  double max_sigma = 0;
  for (const Record& r : rs) {
    if (r.now < back) continue;
    max_sigma = std::max(max_sigma, r.est.position_sigma);
    CHECK(r.est.position_valid);
    CHECK(horizontal_error(r) <= 1.5 * r.est.position_sigma + 0.01);  // the sigma still covers the error
  }
  CHECK(max_sigma < 0.4);  // not "degraded" (0.5 m)
  CHECK(at(rs, back + 1250 * kMs).est.position_sigma < sigma_back);
  CHECK(rs.back().est.position_sigma < 0.05);
}

TEST_CASE("samples late by less than the lag are fused exactly as if they had been on time", "[fusion][core][late]") {
  // Published on the IMU alone past the filter's time (the default), the
  // published estimate is the same as well. With publish_through_camera it
  // also uses whichever camera increments have arrived, so it is better when
  // they arrive earlier; the filter is the same either way.
  Options on_time;
  on_time.configure = [](estimation::fusion::FusionConfig& c) { c.publish_through_camera = false; };
  Options late = on_time;
  late.camera_extra_delay = 100 * kMs;  // 130 ms in all, inside the 150 ms lag
  const auto a = run(on_time, 8 * kSec);
  const auto b = run(late, 8 * kSec);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i].est.position == b[i].est.position);
    REQUIRE(a[i].est.yaw == b[i].est.yaw);
  }
  CHECK(b.back().est.late_inputs == 0);
  Options through;
  through.configure = [](estimation::fusion::FusionConfig& c) { c.publish_through_camera = true; };
  Options late_through = through;
  late_through.camera_extra_delay = 100 * kMs;
  const auto c = run(through, 8 * kSec);
  const auto d = run(late_through, 8 * kSec);
  REQUIRE(c.size() == d.size());
  for (std::size_t i = 0; i < c.size(); ++i) REQUIRE(c[i].est.covariance == d[i].est.covariance);
}

TEST_CASE("samples later than the lag are counted and not fused", "[fusion][core][late]") {
  Options late = odometers_only();
  late.camera_extra_delay = 200 * kMs;
  const auto rs = run(late, 10 * kSec);
  CHECK(rs.back().est.late_inputs > 150);
  CHECK(status(rs.back(), Source::ground_camera).used == 0);
  CHECK(status(rs.back(), Source::laser).active);
}
