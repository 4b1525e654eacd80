#include "hal/replay/angle_repair.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "hal/replay/interpolation.hpp"

namespace hal::replay {

using kit::wrap_angle;

AngleRepairReport repair_angle_series(const std::vector<TimeNs>& t, std::vector<double>& a,
                                      const std::vector<double>* rate, const AngleRepairOptions& o) {
  AngleRepairReport report;
  const std::size_t n = std::min(t.size(), a.size());
  if (n < 3) return report;
  const double pi = std::numbers::pi;

  // 0. A series every raw step of which motion can make is valid as recorded,
  // whatever its range: an unwrapped angle (a yaw that has turned past pi)
  // holds no defect, and nothing of it is flagged.
  bool continuous = true, beyond_pi = false;
  for (std::size_t k = 0; k < n && continuous; ++k) {
    beyond_pi = beyond_pi || std::abs(a[k]) > pi + 1e-6;
    if (k == 0) continue;
    const double dt = std::max(to_seconds(t[k] - t[k - 1]), 0.0);
    continuous = std::abs(a[k] - a[k - 1]) <= o.max_rate * dt;  // false for a NaN too
  }
  if (continuous) {
    report.unwrapped = beyond_pi;
    return report;
  }
  // With a defect: the series is still taken as unwrapped (a value beyond pi
  // is no defect, steps are measured as recorded, the bridges not wrapped)
  // when it passes beyond pi by steps motion can make, more than resync_after
  // times; a wrapped series' values beyond pi are single artefacts or ramps.
  std::size_t smooth_beyond = 0;
  for (std::size_t k = 1; k < n; ++k) {
    const double dt = std::max(to_seconds(t[k] - t[k - 1]), 0.0);
    if (std::abs(a[k]) > pi + 1e-6 && std::abs(a[k] - a[k - 1]) <= o.max_rate * dt) ++smooth_beyond;
  }
  const bool unwrapped = smooth_beyond > o.resync_after;
  report.unwrapped = unwrapped;
  const auto diff = [unwrapped](double x) { return unwrapped ? x : wrap_angle(x); };

  // 1. Flag: out of range, or a step from the last good sample no motion can make.
  std::vector<bool> bad(n, false);
  std::size_t good = n;  // index of the last good sample, none yet
  std::size_t run = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(a[k]) || (!unwrapped && !(std::abs(a[k]) <= pi + 1e-6))) {
      bad[k] = true;
      continue;
    }
    if (good < n) {
      const double dt = to_seconds(t[k] - t[good]);
      const double step = std::abs(diff(a[k] - a[good]));
      if (step > o.max_rate * std::max(dt, 0.0) && run < o.resync_after) {
        bad[k] = true;
        ++run;
        continue;
      }
    }
    good = k;
    run = 0;
  }
  for (std::size_t k = 0; k < n; ++k) report.flagged += bad[k] ? 1 : 0;
  if (report.flagged == 0) return report;

  // 2. Spans: flagged samples within 2*margin+1 of each other merge, then widen.
  std::vector<AngleSpan> spans;
  for (std::size_t k = 0; k < n; ++k) {
    if (!bad[k]) continue;
    const std::size_t lo = k >= o.margin ? k - o.margin : 0;
    const std::size_t hi = std::min(n - 1, k + o.margin);
    if (!spans.empty() && lo <= spans.back().last + 1) {
      spans.back().last = std::max(spans.back().last, hi);
    } else {
      spans.push_back({lo, hi});
    }
  }

  // 3. Bridge each span.
  for (const AngleSpan& s : spans) {
    const bool has_before = s.first > 0;
    const bool has_after = s.last + 1 < n;
    if (!has_before && !has_after) break;
    const std::size_t i0 = has_before ? s.first - 1 : s.last + 1;
    const std::size_t i1 = has_after ? s.last + 1 : s.first - 1;
    if (!has_before || !has_after) {  // at an end of the series: hold the good neighbour
      for (std::size_t k = s.first; k <= s.last; ++k) a[k] = a[i0];
      report.replaced += s.last - s.first + 1;
      report.spans.push_back(s);
      continue;
    }
    const double a0 = a[i0];
    const double total_t = to_seconds(t[i1] - t[i0]);
    // Integrated rate from i0 to each sample (trapezoid), if there is a rate.
    std::vector<double> integ(i1 - i0 + 1, 0.0);
    if (rate != nullptr && rate->size() >= n) {
      for (std::size_t k = i0 + 1; k <= i1; ++k) {
        integ[k - i0] = integ[k - 1 - i0] + 0.5 * ((*rate)[k - 1] + (*rate)[k]) * to_seconds(t[k] - t[k - 1]);
      }
    }
    // The true change: the wrapped end difference, plus whole turns chosen to
    // agree best with the integrated rate (0 without a rate).
    double delta = diff(a[i1] - a0);
    delta += 2.0 * pi * std::round((integ.back() - delta) / (2.0 * pi));
    const double mismatch = delta - integ.back();
    for (std::size_t k = s.first; k <= s.last; ++k) {
      const double f = total_t > 0 ? to_seconds(t[k] - t[i0]) / total_t : 0.0;
      a[k] = diff(a0 + integ[k - i0] + f * mismatch);
    }
    report.replaced += s.last - s.first + 1;
    report.spans.push_back(s);
  }
  return report;
}

std::string repair_text(const std::string& what, const AngleRepairReport& r, bool applied) {
  std::string s = what + ": " + std::to_string(r.flagged) + " impossible samples, " + std::to_string(r.replaced) +
                  (applied ? " replaced in " : " would be replaced in ") + std::to_string(r.spans.size()) +
                  " span(s) [sample index first..last:";
  for (const auto& sp : r.spans) s += " " + std::to_string(sp.first) + ".." + std::to_string(sp.last);
  return s + (applied ? "]" : "], left as recorded (repair off)");
}

}  // namespace hal::replay
