#include "estimation/evaluation/valid_time.hpp"

#include <algorithm>
#include <cstdio>

namespace estimation::evaluation {

namespace {
double seconds(TimeNs ns) { return static_cast<double>(ns) * 1e-9; }
}  // namespace

ValidTime valid_time(const Trajectory& stamps, const std::vector<bool>& valid) {
  ValidTime v;
  const std::size_t n = stamps.size();
  v.samples = n;
  double run_s = 0.0, run_from_s = 0.0;
  bool in_run = false;
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = i < valid.size() && valid[i];
    double dt = 0.0;
    if (i + 1 < n) {
      dt = seconds(stamps[i + 1].t - stamps[i].t);
    } else if (n > 1) {
      dt = seconds(stamps[i].t - stamps[i - 1].t);
    }
    dt = std::max(dt, 0.0);
    v.total_s += dt;
    if (ok) {
      in_run = false;
      continue;
    }
    ++v.invalid_samples;
    v.invalid_s += dt;
    if (!in_run) {
      in_run = true;
      run_s = 0.0;
      run_from_s = seconds(stamps[i].t - stamps.front().t);
    }
    run_s += dt;
    if (run_s > v.longest_invalid_s) {
      v.longest_invalid_s = run_s;
      v.longest_invalid_from_s = run_from_s;
    }
  }
  return v;
}

ValidPairs valid_pairs(const Trajectory& estimate, const Trajectory& truth, const std::vector<bool>& valid) {
  ValidPairs p;
  const std::size_t n = std::min({estimate.size(), truth.size(), valid.size()});
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    p.estimate.push_back(estimate[i]);
    p.truth.push_back(truth[i]);
  }
  return p;
}

std::string valid_time_text(const ValidTime& v) {
  char b[160];
  int k = std::snprintf(b, sizeof b, "invalid %.2f s of %.2f s (%.1f %%)", v.invalid_s, v.total_s, v.invalid_percent());
  if (v.invalid_samples > 0 && k > 0 && static_cast<std::size_t>(k) < sizeof b) {
    std::snprintf(b + k, sizeof b - static_cast<std::size_t>(k), ", longest %.2f s from %.2f s", v.longest_invalid_s,
                  v.longest_invalid_from_s);
  }
  return b;
}

}  // namespace estimation::evaluation
