// render_sequence: renders a ground-camera sequence into an EuRoC-style folder
// (docs/datasets.md), with laser scans of a generated cargo hold (scan0),
// optical-tracker fixes (tracker0) and pressure height (baro0) beside it.
// Host only (writes PNGs). Options: main()'s declarations, or --help.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hal/kit/command_line.hpp"
#include "hal/replay/euroc.hpp"
#include "hal/replay/sfly.hpp"
#include "hal/sim/camera/sequence.hpp"
#include "firmware/sim/sim_description.hpp"
#include "hal/sim/laser/sensor_streams.hpp"

namespace {

constexpr const char* kSkimageData = "/usr/lib/python3/dist-packages/skimage/data/";

std::string default_texture(const std::string& name) {
  if (name == "DS1") return "gravel";
  if (name == "DS2") return "brick";
  if (name == "DS3") return "grass";
  return "synthetic";
}

nlohmann::json box_json(const hal::sim::laser::Box& b) {
  return {{"lo", {b.lo.x(), b.lo.y(), b.lo.z()}}, {"hi", {b.hi.x(), b.hi.y(), b.hi.z()}}};
}

// What render.json records of the hold and the noise of scan0, tracker0, baro0.
nlohmann::json sensor_streams_json(const hal::sim::laser::SensorStreamsSpec& s,
                                   const hal::sim::laser::SensorStreamsReport& r) {
  using nlohmann::json;
  json j;
  j["seed"] = s.seed;
  if (s.scans) {
    const auto& h = r.hold;
    const auto& hs = s.hold;
    json frames = json::array(), pillars = json::array(), clutter = json::array(), plates = json::array();
    for (const auto& b : h.frames) frames.push_back(box_json(b));
    for (const auto& p : h.pillars) pillars.push_back({{"centre", {p.centre.x(), p.centre.y()}}, {"radius", p.radius}});
    for (const auto& b : h.clutter) clutter.push_back(box_json(b));
    for (const auto& b : h.plates) plates.push_back(box_json(b));
    j["hold"] = {{"generator",
                  {{"margin_m", hs.margin},
                   {"margin_jitter_m", hs.margin_jitter},
                   {"min_ceiling_m", hs.ceiling},
                   {"frame_spacing_m", hs.frame_spacing},
                   {"frame_spacing_jitter_m", hs.frame_spacing_jitter},
                   {"frame_depth_m", hs.frame_depth},
                   {"frame_depth_jitter_m", hs.frame_depth_jitter},
                   {"frame_thickness_m", hs.frame_thickness},
                   {"keep_clear_m", hs.keep_clear},
                   {"max_plate_cover", hs.max_plate_cover}}},
                 {"walls", {{"x0", h.x0}, {"x1", h.x1}, {"y0", h.y0}, {"y1", h.y1}}},
                 {"ceiling_m", h.ceiling},
                 {"frames", frames},
                 {"pillars", pillars},
                 {"clutter", clutter},
                 {"plates_under_path", plates}};
    j["scan0"] = {{"scanner", "URG-04LX-UG01 of the vehicle description (firmware/vehicles/pelican.yaml), every step 0..768 a beam, the requested ones measured"},
                  {"scans", r.scans},
                  {"phase_after_first_frame_s", s.scan_phase_s},
                  {"noise_floor_m", s.scanner.noise_floor},
                  {"noise_fraction", s.scanner.noise_fraction},
                  {"grazing_limit_deg", s.scanner.grazing_limit_deg},
                  {"dropout", s.scanner.dropout},
                  {"measured_fraction", r.measured_fraction},
                  {"mirror_readings", r.mirror_readings}};
  }
  if (s.tracker) {
    const auto& t = s.tracker_spec;
    j["tracker0"] = {{"rate_hz", t.rate_hz},
                     {"sigma_m", t.sigma},
                     {"latency_s", {t.latency_min_s, t.latency_max_s}},
                     {"packet_loss", t.packet_loss},
                     {"occlusions_per_minute", t.occlusions_per_minute},
                     {"occlusion_s", {t.occlusion_min_s, t.occlusion_max_s}},
                     {"fixes", r.tracker.fixes},
                     {"lost_packets", r.tracker.lost_packets},
                     {"occlusions", r.tracker.occlusions},
                     {"occluded_fixes", r.tracker.occluded_fixes},
                     {"mean_latency_s", r.tracker.mean_latency_s}};
  }
  if (s.baro) {
    const auto& b = s.baro_spec;
    j["baro0"] = {{"rate_hz", b.rate_hz},
                  {"noise_m", b.noise},
                  {"drift_m_per_sqrt_min", b.drift},
                  {"zero_range_m", b.zero_range},
                  {"samples", r.baro.samples},
                  {"zero_offset_m", r.baro.zero_offset},
                  {"final_bias_m", r.baro.final_bias},
                  {"max_abs_bias_m", r.baro.max_abs_bias}};
  }
  return j;
}

}  // namespace

static int run_program(int argc, char** argv) {
  hal::sim::camera::SequenceOptions o;
  o.camera = firmware::sim::simulated_camera(firmware::builtin_vehicle());  // the vehicle description's camera
  o.seed = 1;
  std::string texture_name, out, sfly_dir = "/work/shared/data/sfly";
  double texel_mm = 2.5;
  // The streams beside the camera's, from the ground truth, seeded apart from
  // the camera's noise (the images do not depend on them).
  hal::sim::laser::SensorStreamsSpec sensors;
  sensors.scans = sensors.tracker = sensors.baro = true;
  hal::kit::CommandLine cl("render_sequence",
                           "Renders a ground-camera sequence into an EuRoC-style folder (docs/datasets.md), with laser\n"
                           "scans of a generated cargo hold (scan0), optical-tracker fixes (tracker0) and pressure\n"
                           "height (baro0) beside it.");
  cl.choice("--name", o.name, {"DS1", "DS2", "DS3", "DS4"}, "the sequence of the paper")
      .required()
      .output_dir("--out", out, "DIR", "the dataset folder (created; its parent must exist)")
      .required()
      .text("--sfly", sfly_dir, "DIR", "the sFly 1LoopDown log (DS1)")
      .text("--texture", texture_name, "T",
            "gravel|brick|grass (CC0 photos of python3-skimage), synthetic,\n"
            "lowtexture, or an image file (default: DS1 gravel, DS2 brick, DS3 grass, DS4 synthetic)")
      .number("--texel-mm", texel_mm, hal::kit::Bounds::above(0), "MM", "floor size of one texture pixel")
      .count("--frames", o.frames, 0, hal::kit::CommandLine::kNoLimit, "N", "frames to render (default: the paper's count)")
      .hide_default()
      .number("--scale", o.scale, hal::kit::Bounds::above(0), "S", "image size factor (1: 752x480)")
      .count("--seed", o.seed, 0, hal::kit::CommandLine::kNoLimit, "N", "noise and trajectory seed")
      .number("--noise", o.noise_sigma, hal::kit::Bounds::at_least(0), "GREY", "Gaussian noise sigma")
      .number("--vignetting", o.vignetting, hal::kit::Bounds::between(0, 1), "V", "corner darkening")
      .number("--exposure-wander", o.exposure_wander, hal::kit::Bounds::at_least(0), "W",
              "relative slow exposure change")
      .number("--blur-ms", o.blur_ms, hal::kit::Bounds::at_least(0), "MS", "motion blur exposure time (0: none)")
      .value("--streams", "LIST",
             "which of scan0,tracker0,baro0 to write beside the camera's\n"
             "(default all three; none: only the camera's streams)",
             [&sensors](std::string_view v) -> std::string {
               sensors.scans = sensors.tracker = sensors.baro = false;
               if (v == "none") return {};
               std::size_t start = 0;
               for (;;) {
                 const auto comma = v.find(',', start);
                 const std::string_view s = v.substr(start, comma == std::string_view::npos ? v.npos : comma - start);
                 if (s == "scan0") sensors.scans = true;
                 else if (s == "tracker0") sensors.tracker = true;
                 else if (s == "baro0") sensors.baro = true;
                 else return "needs a list of scan0, tracker0, baro0, or none";
                 if (comma == std::string_view::npos) return {};
                 start = comma + 1;
               }
             })
      .number("--tracker-hz", sensors.tracker_spec.rate_hz, hal::kit::Bounds::above(0), "HZ", "optical tracker rate")
      .epilog("Host only (writes PNGs). Exit status: 0 written, 1 an input or the writing failed, 2 bad arguments,\n"
              "70 an internal error.");
  if (const auto rc = cl.parse(argc, argv)) return *rc;
  if (texture_name.empty()) texture_name = default_texture(o.name);
  const double texel = texel_mm * 1e-3;

  std::optional<hal::replay::Dataset> log;
  if (o.name == "DS1") {
    auto r = hal::replay::read_sfly(sfly_dir, "1loopDown");
    if (!r) {
      std::fprintf(stderr, "render_sequence: %s\n", r.error().message().c_str());
      return 1;
    }
    log = std::move(r).value();
  }
  auto plan = hal::sim::camera::plan_sequence(o, log ? &*log : nullptr);
  if (!plan) {
    std::fprintf(stderr, "render_sequence: %s\n", plan.error().message().c_str());
    return 1;
  }

  sensors.seed = o.seed;
  sensors.urg = firmware::sim::simulated_urg(firmware::builtin_vehicle());  // and its scanner
  std::optional<hal::sim::laser::SensorStreamsReport> sensor_report;
  if (sensors.scans || sensors.tracker || sensors.baro) {
    auto rep = hal::sim::laser::add_sensor_streams(plan.value().dataset, sensors);
    if (!rep) {
      std::fprintf(stderr, "render_sequence: %s\n", rep.error().message().c_str());
      return 1;
    }
    sensor_report = std::move(rep).value();
  }

  cv::Mat tex;
  if (texture_name == "synthetic") {
    tex = hal::sim::camera::make_synthetic_texture(1024, o.seed);
  } else if (texture_name == "lowtexture") {
    tex = hal::sim::camera::make_low_texture(1024, o.seed);
  } else {
    const std::string file = std::filesystem::exists(texture_name) ? texture_name
                                                                    : std::string(kSkimageData) + texture_name + ".png";
    const cv::Mat img = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      std::fprintf(stderr, "render_sequence: cannot read texture %s (python3-skimage installed?)\n", file.c_str());
      return 1;
    }
    tex = hal::sim::camera::mirror_tile(img);
  }
  auto texture = std::make_shared<hal::sim::camera::FloorTexture>(tex, texel);
  const hal::sim::camera::FloorRenderer renderer(plan.value().camera, texture);

  const auto& frames = plan.value().frames;
  cv::Mat image;
  auto written = hal::replay::write_euroc(out, plan.value().dataset, [&](std::size_t k, const std::string& path) {
    renderer.render(frames[k].exposure, frames[k].effects, image);
    if (k % 100 == 0 || k + 1 == frames.size()) {
      std::fprintf(stderr, "\rrender_sequence %s: frame %zu/%zu", o.name.c_str(), k + 1, frames.size());
    }
    return cv::imwrite(path, image, {cv::IMWRITE_PNG_COMPRESSION, 1});
  });
  std::fprintf(stderr, "\n");
  if (!written) {
    std::fprintf(stderr, "render_sequence: %s\n", written.error().message().c_str());
    return 1;
  }
  nlohmann::json info = {{"name", o.name},
                         {"frames", frames.size()},
                         {"texture", texture_name},
                         {"texel_m", texel},
                         {"scale", o.scale},
                         {"seed", o.seed},
                         {"noise_sigma", o.noise_sigma},
                         {"vignetting", o.vignetting},
                         {"exposure_wander", o.exposure_wander},
                         {"blur_ms", o.blur_ms},
                         {"repairs", plan.value().dataset.repairs}};
  if (sensor_report) info["sensor_streams"] = sensor_streams_json(sensors, *sensor_report);
  std::ofstream(std::filesystem::path(out) / "render.json") << info.dump(2) << "\n";
  std::printf("%s: %zu frames written to %s\n", o.name.c_str(), frames.size(), out.c_str());
  return 0;
}

// Any exception during the work: one line and exit 70 (hal/kit/command_line.hpp), never an abort.
int main(int argc, char** argv) {
  return hal::kit::run_main("render_sequence", [&] { return run_program(argc, argv); });
}
