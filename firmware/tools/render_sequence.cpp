// render_sequence: renders a ground-camera sequence into an EuRoC-style folder
// (docs/datasets.md). Host only (writes PNGs).
//
//   render_sequence --name DS1 --out DIR [--sfly DIR] [--texture NAME|FILE]
//                   [--texel-mm MM] [--frames N] [--scale S] [--seed N]
//                   [--noise GREY] [--vignetting V] [--exposure-wander W] [--blur-ms MS]
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hal/replay/euroc.hpp"
#include "hal/replay/sfly.hpp"
#include "hal/sim/camera/sequence.hpp"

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
               "  --blur-ms MS          motion blur exposure time (default 0: none)\n");
}

std::string default_texture(const std::string& name) {
  if (name == "DS1") return "gravel";
  if (name == "DS2") return "brick";
  if (name == "DS3") return "grass";
  return "synthetic";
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
  if (!a.count("name") || !a.count("out")) {
    usage();
    return 2;
  }
  auto num = [&](const char* key, double def) { return a.count(key) ? std::atof(a[key].c_str()) : def; };

  hal::sim::camera::SequenceOptions o;
  o.name = a["name"];
  o.frames = static_cast<int>(num("frames", 0));
  o.scale = num("scale", 1.0);
  o.seed = static_cast<std::uint64_t>(num("seed", 1));
  o.noise_sigma = num("noise", o.noise_sigma);
  o.vignetting = num("vignetting", o.vignetting);
  o.exposure_wander = num("exposure-wander", o.exposure_wander);
  o.blur_ms = num("blur-ms", 0.0);
  const std::string texture_name = a.count("texture") ? a["texture"] : default_texture(o.name);
  const double texel = num("texel-mm", 2.5) * 1e-3;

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
  std::ofstream(std::filesystem::path(out) / "render.json") << info.dump(2) << "\n";
  std::printf("%s: %zu frames written to %s\n", o.name.c_str(), frames.size(), out.c_str());
  return 0;
}
