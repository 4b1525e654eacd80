// The simulation loop's frames are good enough to fly on: the odometer,
// replayed through the vo_replay code on 100 frames that the fast renderer
// made along a known path, tracks as well as on the exact renderer's frames.
#include <catch2/catch.hpp>
#include <memory>

#include "firmware/sim/sim_description.hpp"
#include "firmware/tools/vo_replay_run.hpp"
#include "hal/sim/camera/fast_floor_renderer.hpp"
#include "hal/sim/camera/sequence.hpp"

using namespace firmware::tools;
namespace cam = hal::sim::camera;

namespace {

struct Run {
  double x_cm, y_cm, end_cm, path_m;
  std::size_t valid;
};

Run replay(const hal::replay::Dataset& d, const std::vector<cv::Mat>& images) {
  ReplayOptions o;
  o.mode = AttitudeMode::groundtruth;
  const auto rep = run_replay(d, o, [&](std::size_t k) { return images[k]; });
  REQUIRE(rep.ok());
  const auto& x = rep.value();
  REQUIRE(x.has_truth);
  REQUIRE(x.frames == images.size());
  const double end = (x.estimate.back().p - x.truth.back().p).head<2>().norm();
  return {x.paper.x_cm, x.paper.y_cm, 100.0 * end, x.path_length_m, x.valid};
}

}  // namespace

TEST_CASE("on 100 fast-rendered frames of a gentle loop at about 1.5 m the odometer ends within 1 cm of the truth") {
  // 5 s of DS2 at cruise (10 s in): 1.2-1.7 m high, with the datasets' noise,
  // vignetting and exposure wander; the synthetic floor at 2.5 mm a texel.
  cam::SequenceOptions so;
  so.camera = firmware::sim::simulated_camera(firmware::builtin_vehicle());
  so.name = "DS2";
  so.first_frame = 200;
  so.frames = 100;
  so.seed = 3;
  auto plan = cam::plan_sequence(so, nullptr);
  REQUIRE(plan.ok());
  const auto& p = plan.value();
  auto tex = std::make_shared<cam::FloorTexture>(cam::make_synthetic_texture(1024, 5), 0.0025);
  cam::FastFloorRenderer fast(p.camera, tex);
  const cam::FloorRenderer exact(p.camera, tex);
  std::vector<cv::Mat> fast_frames, exact_frames;
  for (const auto& f : p.frames) {
    REQUIRE(f.exposure.size() == 1);  // no motion blur in this plan: one pose per frame
    cv::Mat img(p.camera.height, p.camera.width, CV_8U);
    REQUIRE(fast.render(f.exposure.front(), f.effects, {img.data, img.total()}, img.step));
    fast_frames.push_back(img);
    cv::Mat ref;
    exact.render(f.exposure, f.effects, ref);
    exact_frames.push_back(ref);
  }
  const Run a = replay(p.dataset, fast_frames);
  const Run b = replay(p.dataset, exact_frames);
  INFO("fast: mean |dx| " << a.x_cm << " cm, |dy| " << a.y_cm << " cm, end " << a.end_cm << " cm, valid " << a.valid
                          << "; exact: " << b.x_cm << ", " << b.y_cm << ", end " << b.end_cm << " cm, valid " << b.valid
                          << "; path " << a.path_m << " m");
  CHECK(a.path_m > 0.8);  // it does move
  CHECK(a.valid >= 95);
  CHECK(a.end_cm < 1.0);  // 0.10 cm when written (the exact renderer's frames: 0.08 cm)
  CHECK(a.x_cm < 0.5);
  CHECK(a.y_cm < 0.5);
  // As good as on the frames the datasets are made of.
  CHECK(b.valid >= 95);
  CHECK(a.end_cm < b.end_cm + 0.5);
}
