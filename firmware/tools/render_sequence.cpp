// render_sequence: renders a ground-camera sequence into an EuRoC-style folder
// (docs/datasets.md), with laser scans of a generated cargo hold (scan0),
// optical-tracker fixes (tracker0) and pressure height (baro0) beside it.
// Host only (writes PNGs).
//
//   render_sequence --name DS1 --out DIR [--sfly DIR] [--texture NAME|FILE]
//                   [--texel-mm MM] [--frames N] [--scale S] [--seed N]
//                   [--noise GREY] [--vignetting V] [--exposure-wander W] [--blur-ms MS]
//                   [--streams scan0,tracker0,baro0|none] [--tracker-hz HZ]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hal/kit/number_text.hpp"
#include "hal/replay/euroc.hpp"
#include "hal/replay/sfly.hpp"
#include "hal/sim/camera/sequence.hpp"
#include "firmware/sim/sim_description.hpp"
#include "hal/sim/laser/sensor_streams.hpp"

namespace {

constexpr const char* kSkimageData = "/usr/lib/python3/dist-packages/skimage/data/";

void usage() {
  std::fprintf(stderr,
               "usage: render_sequence --name DS1|DS2|DS3|DS4 --out DIR [options]\n"
               "  --sfly DIR            the sFly 1LoopDown log (DS1; default /work/shared/data/sfly)\n"
               "  --texture T           gravel|brick|grass (CC0 photos of python3-skimage), synthetic,\n"
               "                        lowtexture, or an image file (default: per sequence)\n"
               "  --texel-mm MM         floor size of one texture pixel (default 2.5)\n"
               "  --frames N            frames to render (default: the paper's count)\n"
               "  --scale S             image size factor (default 1: 752x480)\n"
               "  --seed N              noise and trajectory seed (default 1)\n"
               "  --noise GREY          Gaussian noise sigma (default 2)\n"
               "  --vignetting V        corner darkening 0..1 (default 0.25)\n"
               "  --exposure-wander W   relative slow exposure change (default 0.08)\n"
               "  --blur-ms MS          motion blur exposure time (default 0: none)\n"
               "  --streams LIST        which of scan0,tracker0,baro0 to write beside the camera's\n"
               "                        (default all three; none: only the camera's streams)\n"
               "  --tracker-hz HZ       optical tracker rate (default 10)\n");
}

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

int main(int argc, char** argv) {
  std::map<std::string, std::string> a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "-h" || k == "--help") {
      usage();
      return 0;
    }
    if (k.rfind("--", 0) != 0 || i + 1 >= argc) {
      usage();
      return 2;
    }
    a[k.substr(2)] = argv[++i];
  }
  static const char* const kKnown[] = {"name",  "out",   "sfly",  "texture",         "texel-mm", "frames",    "scale",
                                       "seed",  "noise", "vignetting", "exposure-wander", "blur-ms", "streams", "tracker-hz"};
  for (const auto& [key, value] : a) {
    bool known = false;
    for (const char* k : kKnown) known = known || key == k;
    if (!known) {
      std::fprintf(stderr, "render_sequence: unknown option '--%s' (see --help)\n", key.c_str());
      return 2;
    }
  }
  if (!a.count("name") || !a.count("out")) {
    usage();
    return 2;
  }
  bool bad_number = false;
  auto num = [&](const char* key, double def) {
    if (!a.count(key)) return def;
    const auto v = hal::kit::parse_double(a[key]);
    if (!v) {
      std::fprintf(stderr, "render_sequence: --%s needs a number, got '%s'\n", key, a[key].c_str());
      bad_number = true;
      return def;
    }
    return *v;
  };

  hal::sim::camera::SequenceOptions o;
  o.name = a["name"];
  o.frames = static_cast<int>(num("frames", 0));
  o.scale = num("scale", 1.0);
  o.camera = firmware::sim::simulated_camera(firmware::builtin_vehicle());  // the vehicle description's camera
  o.seed = static_cast<std::uint64_t>(num("seed", 1));
  o.noise_sigma = num("noise", o.noise_sigma);
  o.vignetting = num("vignetting", o.vignetting);
  o.exposure_wander = num("exposure-wander", o.exposure_wander);
  o.blur_ms = num("blur-ms", 0.0);
  const std::string texture_name = a.count("texture") ? a["texture"] : default_texture(o.name);
  const double texel = num("texel-mm", 2.5) * 1e-3;
  if (bad_number) return 2;
  if (o.frames < 0 || o.scale <= 0 || texel <= 0) {
    std::fprintf(stderr, "render_sequence: --frames must be >= 0, --scale and --texel-mm > 0\n");
    return 2;
  }

  std::optional<hal::replay::Dataset> log;
  if (o.name == "DS1") {
    const std::string dir = a.count("sfly") ? a["sfly"] : "/work/shared/data/sfly";
    auto r = hal::replay::read_sfly(dir, "1loopDown");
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

  // The streams beside the camera's, from the ground truth, seeded apart from
  // the camera's noise (the images do not depend on them).
  hal::sim::laser::SensorStreamsSpec sensors;
  sensors.seed = o.seed;
  sensors.urg = firmware::sim::simulated_urg(firmware::builtin_vehicle());  // and its scanner
  const std::string streams = a.count("streams") ? a["streams"] : "scan0,tracker0,baro0";
  sensors.scans = streams.find("scan0") != std::string::npos;
  sensors.tracker = streams.find("tracker0") != std::string::npos;
  sensors.baro = streams.find("baro0") != std::string::npos;
  if (streams != "none" && !sensors.scans && !sensors.tracker && !sensors.baro) {
    std::fprintf(stderr, "render_sequence: --streams takes a list of scan0, tracker0, baro0, or none\n");
    return 2;
  }
  sensors.tracker_spec.rate_hz = num("tracker-hz", sensors.tracker_spec.rate_hz);
  if (bad_number) return 2;
  if (sensors.tracker_spec.rate_hz <= 0.0) {
    std::fprintf(stderr, "render_sequence: --tracker-hz must be positive\n");
    return 2;
  }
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

  const std::string out = a["out"];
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
