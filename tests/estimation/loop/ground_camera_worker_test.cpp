// The camera thread's side of the loop on a short rendered sequence: frames
// wait for their attitude, are matched with the forwarded attitude, gyro and
// height, and come out as increments that add up to the true motion.
#include "firmware/sim/sim_description.hpp"
#include "estimation/loop/ground_camera_worker.hpp"

#include <catch2/catch.hpp>
#include <memory>

#include "firmware/tools/vo_replay_run.hpp"
#include "hal/replay/interpolation.hpp"
#include "hal/sim/camera/sequence.hpp"

namespace cam = hal::sim::camera;
namespace el = estimation::loop;
namespace ef = estimation::fusion;

namespace {

struct Rendered {
  hal::replay::Dataset dataset;
  std::vector<cv::Mat> images;
};

const Rendered& cruise() {
  static const Rendered r = [] {
    cam::SequenceOptions o;
    o.camera = firmware::sim::simulated_camera(firmware::builtin_vehicle());
    o.name = "DS2";
    o.first_frame = 200;  // 10 s in, at cruise speed
    o.frames = 30;
    o.seed = 3;
    auto plan = cam::plan_sequence(o, nullptr);
    REQUIRE(plan.ok());
    auto tex = std::make_shared<cam::FloorTexture>(cam::make_synthetic_texture(1024, 5), 0.0025);
    const cam::FloorRenderer renderer(plan.value().camera, tex);
    Rendered out;
    out.dataset = plan.value().dataset;
    for (const auto& f : plan.value().frames) {
      cv::Mat img;
      renderer.render(f.exposure, f.effects, img);
      out.images.push_back(img);
    }
    return out;
  }();
  return r;
}

}  // namespace

TEST_CASE("camera frames wait for their attitude, then become increments that add up to the true motion",
          "[loop][camera]") {
  const Rendered& r = cruise();
  const hal::replay::Dataset& d = r.dataset;
  auto out = std::make_unique<hal::SpscRing<ef::OdometryInput>>(64);
  el::GroundCameraWorker worker(firmware::tools::camera_of(d.camera), d.camera.T_BS,
                                estimation::vo::OdometerConfig::defaults(), *out);
  std::size_t att = 0, imu = 0, hgt = 0;
  // Forward, as the loop does, everything up to time t.
  auto forward_until = [&](hal::TimeNs t) {
    for (; att < d.attitude.size() && d.attitude[att].t <= t; ++att)
      REQUIRE(worker.attitude_in().try_push({d.attitude[att].t, d.attitude[att].roll, d.attitude[att].pitch,
                                             d.attitude[att].yaw}));
    for (; imu < d.imu.size() && d.imu[imu].t <= t; ++imu) {
      ef::ImuInput m;
      m.t = d.imu[imu].t;
      m.gyro = d.imu[imu].gyro;
      m.accel = d.imu[imu].accel;
      REQUIRE(worker.imu_in().try_push(m));
    }
    for (; hgt < d.height.size() && d.height[hgt].t <= t; ++hgt)
      worker.height_in().try_push({d.height[hgt].t, d.height[hgt].height, true, 0});
  };

  // Before its attitude is there, a frame waits.
  forward_until(d.frames[0].t - 30'000'000);
  CHECK(worker.process({d.frames[0].t, r.images[0]}) == el::GroundCameraWorker::Result::waiting);

  std::vector<ef::OdometryInput> incs;
  for (std::size_t k = 0; k < r.images.size(); ++k) {
    forward_until(d.frames[k].t + 20'000'000);  // the attitude has come 20 ms after the exposure
    REQUIRE(worker.process({d.frames[k].t, r.images[k]}) == el::GroundCameraWorker::Result::processed);
    ef::OdometryInput in;
    while (out->try_pop(in)) incs.push_back(in);
  }
  REQUIRE(incs.size() == r.images.size());
  CHECK(worker.counters().valid >= 26);

  // Chain the increments from the true first pose and compare with the truth.
  const auto p0 = hal::replay::pose_at(d.groundtruth, d.frames[0].t);
  REQUIRE(p0);
  double x = p0->p.x(), y = p0->p.y(), yaw = hal::replay::rpy_from_quaternion(p0->q).z();
  hal::TimeNs last = d.frames[0].t;
  for (const ef::OdometryInput& in : incs) {
    if (!in.valid) continue;
    REQUIRE(in.t_prev == last);  // each increment starts at the previous frame
    x += std::cos(yaw) * in.dx - std::sin(yaw) * in.dy;
    y += std::sin(yaw) * in.dx + std::cos(yaw) * in.dy;
    yaw += in.dyaw;
    last = in.t;
    CHECK(in.covariance(0, 0) > 0.0);
  }
  const auto p1 = hal::replay::pose_at(d.groundtruth, last);
  REQUIRE(p1);
  const double moved = (p1->p - p0->p).head<2>().norm();
  INFO("moved " << moved << " m; chained end off by " << std::hypot(x - p1->p.x(), y - p1->p.y()) << " m");
  CHECK(moved > 0.3);
  CHECK(std::hypot(x - p1->p.x(), y - p1->p.y()) < 0.05);
}

TEST_CASE("a frame whose attitude stream has stopped is dropped, not waited for", "[loop][camera]") {
  const Rendered& r = cruise();
  const hal::replay::Dataset& d = r.dataset;
  auto out = std::make_unique<hal::SpscRing<ef::OdometryInput>>(8);
  el::GroundCameraWorker worker(firmware::tools::camera_of(d.camera), d.camera.T_BS,
                                estimation::vo::OdometerConfig::defaults(), *out);
  worker.attitude_in().try_push({d.frames[0].t - 500'000'000, 0.0, 0.0, 0.0});
  worker.height_in().try_push({d.frames[0].t - 500'000'000, 1.0, true, 0});
  CHECK(worker.process({d.frames[0].t, r.images[0]}) == el::GroundCameraWorker::Result::dropped);
  CHECK(worker.counters().dropped_no_attitude == 1);
  ef::OdometryInput in;
  CHECK_FALSE(out->try_pop(in));
}
