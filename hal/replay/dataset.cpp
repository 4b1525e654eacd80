#include "hal/replay/dataset.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "hal/replay/euroc.hpp"
#include "hal/replay/sfly.hpp"

namespace hal::replay {

kit::Result<Dataset> load_dataset(const std::string& path, const ReadOptions& options) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(path)) return ReadError{path, 0, "not a folder"};
  if (fs::is_directory(fs::path(path) / "mav0") || fs::is_directory(fs::path(path) / "cam0")) return read_euroc(path, options);
  for (const auto& e : fs::directory_iterator(path)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("imu_", 0) == 0) return read_sfly(path, "", options);
  }
  return ReadError{path, 0, "neither an EuRoC folder (mav0/) nor an sFly folder (imu_<seq>.txt)"};
}

namespace {

struct Span {
  const char* name;
  TimeNs first, last;
  bool present;
};

template <class Samples>
Span span_of(const char* name, const Samples& v) {
  if (v.empty()) return {name, 0, 0, false};
  return {name, v.front().t, v.back().t, true};
}

}  // namespace

std::vector<std::string> coverage_warnings(const Dataset& d) {
  const Span spans[] = {span_of("cam0", d.frames),     span_of("attitude0", d.attitude),
                        span_of("height0", d.height),  span_of("imu0", d.imu),
                        span_of("groundtruth", d.groundtruth), span_of("scan0", d.scans),
                        span_of("tracker0", d.tracker), span_of("baro0", d.baro)};
  const Span* longest = nullptr;
  for (const Span& s : spans) {
    if (s.present && (longest == nullptr || s.last - s.first > longest->last - longest->first)) longest = &s;
  }
  std::vector<std::string> out;
  if (longest == nullptr || longest->last <= longest->first) return out;
  const double whole = to_seconds(longest->last - longest->first);
  for (const Span& s : spans) {
    if (!s.present || &s == longest) continue;
    const double covered = to_seconds(std::min(s.last, longest->last) - std::max(s.first, longest->first));
    // Ends trimmed by less than a second (a render's padding, a sensor's
    // start-up) are no news: it takes 10 % of the span and a second.
    const double missing = whole - std::max(covered, 0.0);
    if (missing <= 0.1 * whole || missing <= 1.0) continue;
    char line[256];
    std::snprintf(line, sizeof line, "%s covers %.1f s (%.3f..%.3f s) of the %.1f s of %s (%.3f..%.3f s)", s.name,
                  std::max(covered, 0.0), to_seconds(s.first), to_seconds(s.last), whole, longest->name,
                  to_seconds(longest->first), to_seconds(longest->last));
    out.emplace_back(line);
  }
  return out;
}

}  // namespace hal::replay
