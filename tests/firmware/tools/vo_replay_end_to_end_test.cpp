// End to end: a short sequence rendered in memory, replayed through the same
// code as the vo_replay tool (firmware::tools::run_replay), with error bounds.
#include <catch2/catch.hpp>
#include <memory>

#include "firmware/sim/sim_description.hpp"
#include "firmware/tools/vo_replay_run.hpp"
#include "hal/sim/camera/sequence.hpp"

using namespace firmware::tools;
namespace cam = hal::sim::camera;

namespace {

struct Rendered {
  hal::replay::Dataset dataset;
  std::vector<cv::Mat> images;
};

Rendered render(const std::string& name, int first, int frames, const cv::Mat& texture, double scale) {
  cam::SequenceOptions o;
  o.camera = firmware::sim::simulated_camera(firmware::builtin_vehicle());
  o.name = name;
  o.first_frame = first;
  o.frames = frames;
  o.scale = scale;
  o.seed = 3;
  auto plan = cam::plan_sequence(o, nullptr);
  REQUIRE(plan.ok());
  auto tex = std::make_shared<cam::FloorTexture>(texture, 0.0025);
  const cam::FloorRenderer r(plan.value().camera, tex);
  Rendered out;
  out.dataset = plan.value().dataset;
  for (const auto& f : plan.value().frames) {
    cv::Mat img;
    r.render(f.exposure, f.effects, img);
    out.images.push_back(img);
  }
  return out;
}

const Rendered& loops() {
  // 2 s of DS2 at cruise speed (10 s in), the synthetic floor.
  static const Rendered r = render("DS2", 200, 40, cam::make_synthetic_texture(1024, 5), 1.0);
  return r;
}

}  // namespace

TEST_CASE("replayed with true attitude, the odometer tracks a rendered loop within 2 cm") {
  const Rendered& r = loops();
  ReplayOptions o;
  o.mode = AttitudeMode::groundtruth;
  const auto rep = run_replay(r.dataset, o, [&](std::size_t k) { return r.images[k]; });
  REQUIRE(rep.ok());
  const auto& x = rep.value();
  CHECK(x.frames == 40);
  CHECK(x.valid >= 36);
  REQUIRE(x.has_truth);
  INFO("x " << x.paper.x_cm << " cm, y " << x.paper.y_cm << " cm, path " << x.path_length_m << " m");
  CHECK(x.path_length_m > 0.4);  // it does move
  CHECK(x.paper.x_cm < 2.0);
  CHECK(x.paper.y_cm < 2.0);
  CHECK(x.paper.yaw_deg < 0.05);  // the fed yaw
  // The estimate starts at the ground truth's first pose.
  CHECK((x.estimate.front().p - x.truth.front().p).head<2>().norm() < 1e-9);
  CHECK(x.stages.size() == 8);
}

TEST_CASE("replayed with onboard roll and pitch and no yaw, the odometer stays within 5 cm and 1 degree") {
  const Rendered& r = loops();
  ReplayOptions o;
  o.mode = AttitudeMode::onboard;
  const auto rep = run_replay(r.dataset, o, [&](std::size_t k) { return r.images[k]; });
  REQUIRE(rep.ok());
  const auto& x = rep.value();
  INFO("x " << x.paper.x_cm << " cm, y " << x.paper.y_cm << " cm, yaw " << x.paper.yaw_deg << " deg");
  CHECK(x.valid >= 36);
  CHECK(x.paper.x_cm < 5.0);
  CHECK(x.paper.y_cm < 5.0);
  CHECK(x.paper.yaw_deg < 1.0);
  CHECK(x.paper.yaw_deg > 0.0);  // heading is the odometer's own here
}

// +-3 grey levels of smooth shading under 2 grey levels of noise and the
// vignetting: nothing a tracker can lock onto. Before the texture measure took
// the noise out (it was the mean absolute gradient, which read this noise as
// 1.1 grey levels per pixel), the odometer reported 11 of 12 frames valid here
// while its pose wandered off with the noise.
TEST_CASE("over a floor without texture the replay says textureless and holds its pose") {
  const Rendered r = render("DS4", 400, 12, cam::make_low_texture(512, 2), 0.5);
  ReplayOptions o;
  o.mode = AttitudeMode::groundtruth;
  const auto rep = run_replay(r.dataset, o, [&](std::size_t k) { return r.images[k]; });
  REQUIRE(rep.ok());
  const auto& x = rep.value();
  REQUIRE(x.has_truth);
  int textureless = 0;
  for (const auto& out : x.outputs) {
    if (!out.valid) CHECK(out.reason != estimation::vo::NoMeasurementReason::none);
    textureless += out.reason == estimation::vo::NoMeasurementReason::textureless ? 1 : 0;
  }
  INFO("valid " << x.valid << " of " << x.frames << ", textureless " << textureless);
  CHECK(textureless == static_cast<int>(x.frames));
  // No measurement, no motion: the pose stays where it started (the truth's first pose).
  for (std::size_t i = 0; i < x.estimate.size(); ++i) {
    CHECK((x.estimate[i].p - x.truth.front().p).head<2>().norm() < 1e-9);
  }
}

TEST_CASE("a frame that cannot be loaded stops the replay with the frame's file") {
  Rendered r = render("DS4", 0, 3, cam::make_synthetic_texture(256, 1), 0.5);
  r.dataset.frames[1].path = "/nowhere/f1.png";
  const auto rep = run_replay(r.dataset, ReplayOptions{}, [&](std::size_t k) { return k == 1 ? cv::Mat() : r.images[k]; });
  REQUIRE_FALSE(rep.ok());
  CHECK(rep.error().where() == "/nowhere/f1.png");
}

TEST_CASE("the paper's Table 1 rows are known for DS1-DS4 in both modes") {
  const auto p = paper_row("DS1", AttitudeMode::onboard);
  REQUIRE(p);
  CHECK(p->x_cm == 12.10);
  CHECK(paper_row("DS3", AttitudeMode::groundtruth)->frames == 2401);
  CHECK_FALSE(paper_row("DS9", AttitudeMode::onboard));
}
