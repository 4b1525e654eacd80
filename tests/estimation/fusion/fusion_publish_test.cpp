// The published estimate (issue 17 part 2): the filter runs 150 ms behind
// (the lag, for the tracker's latency) and what it publishes is predicted
// forward to now. The camera's increments arrive 20-25 ms after their frame,
// so most of that span is covered by increments already queued: the forward
// prediction is carried through them (FusionConfig::publish_through_camera),
// not through the IMU alone, and the filter itself is left as it was.
#include <catch2/catch.hpp>
#include <cmath>

#include "estimation/fusion/fusion_core.hpp"
#include "tests/estimation/fusion/fusion_scenario.hpp"

using namespace fusion_test;
using estimation::fusion::FusionConfig;
using estimation::fusion::Source;

namespace {

constexpr TimeNs kDuration = 30 * kSec;

// The ellipse flight, camera as the only x-y source (no laser, no tracker),
// a camera that errs by 0.3 mm a frame and reports 2 mm (as the real one is
// cautious), published through its queued increments or on the IMU alone.
std::vector<Record> fly(bool through_camera, bool tracker) {
  Options o;
  o.tracker = tracker;
  o.laser = false;
  o.camera_sigma = 0.0003;
  o.configure = [through_camera](FusionConfig& c) { c.publish_through_camera = through_camera; };
  return run(o, kDuration);
}

double rms(const std::vector<Record>& rs, double (*error)(const Record&)) {
  double sum = 0.0;
  int n = 0;
  for (const Record& r : rs) {
    if (r.now < 2 * kSec) continue;
    const double e = error(r);
    sum += e * e;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

double yaw_error(const Record& r) { return std::remainder(r.est.yaw - r.truth.yaw, 2.0 * kPi); }

}  // namespace

TEST_CASE("the published estimate is predicted through the camera increments already queued", "[fusion][publish]") {
  // With the tracker, so that the filter at its own time is close to the
  // truth and what is measured is the forward prediction's error (without it
  // the filter's own drift, 1.7 cm rms here, hides the 0.1 mm).
  const auto imu_only = fly(false, true);
  const auto through = fly(true, true);
  REQUIRE(imu_only.size() == through.size());
  const double e_imu = rms(imu_only, horizontal_error), e_cam = rms(through, horizontal_error);
  INFO("published x-y rms: IMU only " << e_imu << " m, through the camera " << e_cam << " m");
  CHECK(e_cam < 0.9 * e_imu);
  // This camera's yaw is 1 mrad a frame, no better than the gyro over 150 ms.
  CHECK(rms(through, yaw_error) <= rms(imu_only, yaw_error) * 1.02);
  // The filter is not touched: what it fused, and its covariance, are the same.
  for (std::size_t i = 0; i < through.size(); ++i) {
    REQUIRE(through[i].est.t_filter == imu_only[i].est.t_filter);
    REQUIRE(through[i].est.covariance == imu_only[i].est.covariance);
    REQUIRE(through[i].est.sources[static_cast<std::size_t>(Source::ground_camera)].used ==
            imu_only[i].est.sources[static_cast<std::size_t>(Source::ground_camera)].used);
  }
  CHECK(through.back().est.position_valid);
}

TEST_CASE("without the camera the published estimate is the IMU's forward prediction as before", "[fusion][publish]") {
  // Laser and tracker, no camera: the option changes nothing.
  auto fly_no_camera = [](bool through_camera) {
    Options o;
    o.ground_camera = false;
    o.configure = [through_camera](FusionConfig& c) { c.publish_through_camera = through_camera; };
    return run(o, 8 * kSec);
  };
  const auto a = fly_no_camera(false), b = fly_no_camera(true);
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i].est.position == b[i].est.position);
    REQUIRE(a[i].est.yaw == b[i].est.yaw);
  }
}

TEST_CASE("a camera increment the filter would refuse does not move the published estimate", "[fusion][publish]") {
  // The camera reports motion that did not happen from 10 s (camera_wrong):
  // the filter's gate refuses it, and so does the forward copy, so the
  // published estimate stays within what the IMU-only prediction gives.
  auto fly_wrong = [](bool through_camera) {
    Options o;
    o.tracker = false;
    o.laser = false;
    o.faults.push_back({Fault::camera_wrong, 10 * kSec, 11 * kSec});
    o.configure = [through_camera](FusionConfig& c) { c.publish_through_camera = through_camera; };
    return run(o, 14 * kSec);
  };
  const auto imu_only = fly_wrong(false), through = fly_wrong(true);
  const double jump_imu = max_jump(imu_only, 9 * kSec, 14 * kSec);
  const double jump_cam = max_jump(through, 9 * kSec, 14 * kSec);
  INFO("largest step: IMU only " << jump_imu << " m, through the camera " << jump_cam << " m");
  CHECK(jump_cam <= jump_imu + 0.005);
  CHECK(max_horizontal_error(through, 9 * kSec, 14 * kSec) <= max_horizontal_error(imu_only, 9 * kSec, 14 * kSec) + 0.01);
}
