// replay_hil: a dataset's streams through the device emulators into the
// flight image's topology (firmware/sim/replay_hil.hpp), scored against its
// ground truth; with --against-fusion-replay also the same dataset through
// fusion_replay's direct path, and the difference between the two.
//
// Options: run()'s declarations, or --help.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "firmware/sim/replay_hil.hpp"
#include "firmware/tools/fusion_replay_run.hpp"
#include "firmware/tools/vo_replay_run.hpp"
#include "hal/kit/command_line.hpp"

namespace {

int run(int argc, char** argv) {
  namespace ft = firmware::tools;
  std::string dataset;
  firmware::sim::ReplayHilOptions options;
  bool against = false, quiet = false;
  hal::replay::ReadOptions read;
  hal::kit::CommandLine cl("replay_hil",
                           "The dataset's scans as SCIP bytes, attitude/IMU/heights as AscTec frames, images through\n"
                           "the V4L2 emulator, tracker fixes as the base station's, into the flight image's topology,\n"
                           "scored against its ground truth.");
  cl.positional("DATASET", dataset, "a dataset folder (docs/datasets.md)");
  options.sources.declare_switches(cl);
  cl.flag("--against-fusion-replay", against, "also replay it directly (fusion_replay) and print the difference")
      .off_switch("--no-repair", read.repair_angles,
                  "leave angles no motion can make as recorded (default: bridged,\n"
              "each repair listed with its count and spans)")
      .flag("--quiet", quiet, "no progress line")
      .epilog("Exit status: 0 done, 1 the dataset could not be read or replayed, 2 bad arguments,\n"
              "70 an internal error.");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  auto loaded = hal::replay::load_dataset(dataset, read);
  if (!loaded) {
    std::fprintf(stderr, "replay_hil: %s\n", loaded.error().message().c_str());
    return 1;
  }
  const hal::replay::Dataset& d = loaded.value();
  for (const auto& rep : d.repairs) {
    std::fprintf(stderr, "replay_hil: %s %s\n", read.repair_angles ? "repaired" : "not repaired", rep.c_str());
  }
  for (const auto& w : hal::replay::coverage_warnings(d)) std::fprintf(stderr, "replay_hil: warning: %s\n", w.c_str());
  const bool bar = !quiet && isatty(STDERR_FILENO) != 0;
  if (bar) {
    options.progress = [](double done, double total) {
      std::fprintf(stderr, "\rreplay_hil: %.0f / %.0f s", done, total);
      std::fflush(stderr);
    };
  }
  auto r = firmware::sim::run_replay_hil(d, options);
  if (bar) std::fprintf(stderr, "\r%40s\r", "");
  if (!r) {
    std::fprintf(stderr, "replay_hil: %s\n", r.error().message().c_str());
    return 1;
  }
  const firmware::sim::ReplayHilReport& h = r.value();
  if (h.frames_unusable > 0) {
    std::fprintf(stderr, "replay_hil: warning: %llu captures served black, their recorded frame unusable (first: %s)\n",
                 static_cast<unsigned long long>(h.frames_unusable), h.first_unusable.c_str());
  }
  std::printf("through the emulators: %llu scans sent, %llu published; %llu autopilot frames; %llu frames captured, "
              "%llu processed; %llu tracker fixes; %.1f s wall for %.1f s of data\n",
              static_cast<unsigned long long>(h.scans_sent), static_cast<unsigned long long>(h.scans_published),
              static_cast<unsigned long long>(h.autopilot_frames), static_cast<unsigned long long>(h.frames_captured),
              static_cast<unsigned long long>(h.frames_processed), static_cast<unsigned long long>(h.tracker_fixes),
              h.wall_s, static_cast<double>(h.fusion.steps) * 0.01);
  std::vector<ft::FusionReplayReport> rows{h.fusion};
  rows.back().label = "emulators: " + h.fusion.label;
  if (against) {
    std::vector<estimation::vo::OdometerOutput> vo;
    if (options.sources.ground_camera && !d.frames.empty()) {
      ft::ReplayOptions vo_options;
      vo_options.mode = ft::AttitudeMode::onboard;
      auto v = ft::run_replay(d, vo_options, [&](std::size_t k) { return cv::imread(d.frames[k].path, cv::IMREAD_GRAYSCALE); },
                              nullptr);
      if (!v) {
        std::fprintf(stderr, "replay_hil: %s\n", v.error().message().c_str());
        return 1;
      }
      vo = v.value().outputs;
    }
    ft::FusionReplayOptions fo;
    fo.sources = options.sources;
    fo.start_velocity_from_truth = false;  // as the image's topology starts: at rest
    auto f = ft::run_fusion_replay(d, vo, fo);
    if (!f) {
      std::fprintf(stderr, "replay_hil: %s\n", f.error().message().c_str());
      return 1;
    }
    rows.push_back(f.value());
    rows.back().label = "fusion_replay: " + f.value().label;
  }
  std::fputs(ft::fusion_table(rows).c_str(), stdout);
  if (against) {
    const ft::FusionReplayReport& a = rows[0];
    const ft::FusionReplayReport& b = rows[1];
    std::printf("difference (emulators - fusion_replay): ATE %+.3f m, x %+.2f cm, y %+.2f cm, yaw %+.2f deg, "
                "valid %+.1f %%\n",
                a.ate_m - b.ate_m, a.paper.x_cm - b.paper.x_cm, a.paper.y_cm - b.paper.y_cm,
                a.paper.yaw_deg - b.paper.yaw_deg, 100.0 * (a.valid_fraction - b.valid_fraction));
  }
  return 0;
}

}  // namespace

// Any exception during the work: one line and exit 70, never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("replay_hil", [&] { return run(argc, argv); });
}
