// Replay with mocked drivers: a rendered dataset's streams played through the
// URG, AscTec and V4L2 emulators into the flight image's topology give the
// fused estimate fusion_replay gives on the same dataset, within the bounds
// its header explains (the drivers' own receive stamps, the LL's poll rate and
// units, the camera's own capture clock).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "firmware/sim/replay_hil.hpp"
#include "firmware/tools/fusion_replay_run.hpp"
#include "firmware/tools/vo_replay_run.hpp"

namespace {

// 5 s of DS2 (no sFly log needed) on the synthetic floor, with scan0, tracker0, baro0.
const hal::replay::Dataset& dataset() {
  static const hal::replay::Dataset d = [] {
    char dir[] = "/tmp/mav-replay-hil-XXXXXX";
    REQUIRE(mkdtemp(dir) != nullptr);
    const std::string cmd = std::string(MAV_RENDER_SEQUENCE) + " --name DS2 --frames 100 --texture synthetic --out " +
                            dir + " >/dev/null 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    auto loaded = hal::replay::load_dataset(dir);
    REQUIRE(loaded.ok());
    return loaded.value();
  }();
  return d;
}

}  // namespace

TEST_CASE("replayed through the emulators and the real drivers, a dataset fuses as fusion_replay fuses it") {
  const hal::replay::Dataset& d = dataset();
  REQUIRE(d.frames.size() == 100);
  REQUIRE(!d.scans.empty());
  REQUIRE(!d.tracker.empty());

  auto h = firmware::sim::run_replay_hil(d, {});
  REQUIRE(h.ok());
  const firmware::sim::ReplayHilReport& r = h.value();
  // Every stream went through its device's wire protocol.
  CHECK(r.scans_sent >= d.scans.size() - 2);
  CHECK(r.scans_published == r.scans_sent);
  CHECK(r.autopilot_frames > 150);                   // ~40 Hz for 5 s
  CHECK(r.frames_processed >= d.frames.size() - 5);  // the first frames come while the camera starts
  CHECK(r.tracker_fixes == d.tracker.size());

  firmware::tools::ReplayOptions vo_options;
  auto vo = firmware::tools::run_replay(
      d, vo_options, [&](std::size_t k) { return cv::imread(d.frames[k].path, cv::IMREAD_GRAYSCALE); }, nullptr);
  REQUIRE(vo.ok());
  firmware::tools::FusionReplayOptions fo;
  fo.start_velocity_from_truth = false;  // the image's topology starts at rest
  auto f = firmware::tools::run_fusion_replay(d, vo.value().outputs, fo);
  REQUIRE(f.ok());
  const firmware::tools::FusionReplayReport& a = r.fusion;
  const firmware::tools::FusionReplayReport& b = f.value();
  INFO("emulators: ATE " << a.ate_m << " m, x " << a.paper.x_cm << " cm, y " << a.paper.y_cm << " cm, yaw "
                         << a.paper.yaw_deg << " deg; fusion_replay: ATE " << b.ate_m << " m, x " << b.paper.x_cm
                         << " cm, y " << b.paper.y_cm << " cm, yaw " << b.paper.yaw_deg << " deg");
  CHECK(a.ate_m < 0.03);
  CHECK(std::abs(a.ate_m - b.ate_m) < 0.01);
  CHECK(std::abs(a.paper.x_cm - b.paper.x_cm) < 0.5);
  CHECK(std::abs(a.paper.y_cm - b.paper.y_cm) < 0.5);
  CHECK(std::abs(a.paper.yaw_deg - b.paper.yaw_deg) < 1.5);
  CHECK(a.valid_fraction > 0.9);
  // Each source was used through the drivers as often as directly (give or take the start-up).
  namespace ef = estimation::fusion;
  for (ef::Source s : {ef::Source::ground_camera, ef::Source::laser, ef::Source::tracker}) {
    const auto i = static_cast<std::size_t>(s);
    INFO(ef::to_string(s));
    CHECK(a.sources[i].used + 6 >= b.sources[i].used);
  }
  std::filesystem::remove_all(d.root);
}

TEST_CASE("replay through the emulators refuses a dataset without attitude or ground truth, saying which") {
  hal::replay::Dataset d;
  d.root = "/nowhere";
  auto r = firmware::sim::run_replay_hil(d, {});
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message().find("attitude0") != std::string::npos);
  d.attitude.push_back({0, 0, 0, 0});
  r = firmware::sim::run_replay_hil(d, {});
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message().find("ground truth") != std::string::npos);
}
