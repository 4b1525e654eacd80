#include "firmware/sim/flight_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace firmware::sim {

namespace {
const cv::Scalar kPlan(40, 40, 220);      // red: the plan
const cv::Scalar kFlown(200, 90, 20);     // blue: the flown truth
const cv::Scalar kEstimate(0, 150, 255);  // orange: the estimate
const cv::Scalar kRef(60, 160, 60);       // green: the reference
const cv::Scalar kGrid(220, 220, 220);
const cv::Scalar kText(30, 30, 30);
const cv::Scalar kSourceIn(60, 170, 60), kSourceOut(60, 60, 220), kSourceOff(225, 225, 225);

void label(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.5) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}

std::string num(double v) {
  char b[24];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Background of a phase in the time plots (light, so the curves stay readable).
cv::Scalar phase_colour(control::FlightPhase p) {
  using P = control::FlightPhase;
  switch (p) {
    case P::arming:
    case P::armed_idle:
    case P::taking_off: return {200, 245, 255};     // light yellow
    case P::holding:
    case P::to_waypoint: return {250, 235, 215};    // light blue
    case P::at_waypoint: return {215, 245, 215};    // light green
    case P::landing: return {245, 220, 240};       // light violet
    case P::failsafe_hold:
    case P::failsafe_land:
    case P::descend_blind: return {205, 205, 255};  // light red
    case P::pilot_control: return {200, 200, 200};  // grey
    case P::idle:
    case P::disarmed: break;
  }
  return {255, 255, 255};
}

// Shades the phases behind a time plot of the box, t in [0, t_max].
void shade_phases(cv::Mat& img, const cv::Rect& box, const std::vector<PlotSample>& samples, double t_max) {
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const cv::Scalar c = phase_colour(samples[k].phase);
    if (c == cv::Scalar(255, 255, 255)) continue;
    const int xa = box.x + static_cast<int>(samples[k - 1].t / t_max * box.width);
    const int xb = box.x + static_cast<int>(samples[k].t / t_max * box.width);
    cv::rectangle(img, cv::Point(xa, box.y), cv::Point(std::max(xb, xa + 1), box.y + box.height), c, cv::FILLED);
  }
}

// The spans as brackets along the top of a time plot, labelled, with a line at each start.
void mark_spans(cv::Mat& img, const cv::Rect& box, const std::vector<PlotSpan>& spans, double t_max, bool labels) {
  const cv::Scalar kSpan(20, 20, 160);
  int row = 0;
  for (const PlotSpan& sp : spans) {
    if (sp.t0 > t_max) continue;
    const double t1 = sp.t1 < 0 ? t_max : std::min(sp.t1, t_max);
    const int xa = box.x + static_cast<int>(std::max(0.0, sp.t0) / t_max * box.width);
    const int xb = box.x + static_cast<int>(t1 / t_max * box.width);
    const int y = box.y + 6 + 16 * (row % 4);
    cv::line(img, cv::Point(xa, box.y), cv::Point(xa, box.y + box.height), kSpan, 1, cv::LINE_AA);
    cv::line(img, cv::Point(xa, y), cv::Point(std::max(xb, xa + 2), y), kSpan, 3);
    if (labels) {
      int base = 0;
      const int tw = cv::getTextSize(sp.label, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &base).width;
      const int tx = xa + 4 + tw > box.x + box.width ? xa - 4 - tw : xa + 4;  // keep it inside the plot
      cv::putText(img, sp.label, cv::Point(tx, y + 13), cv::FONT_HERSHEY_SIMPLEX, 0.4, kSpan, 1, cv::LINE_AA);
    }
    ++row;
  }
}

// The error plot's largest scale [m]: beyond it the curves are cut, and marked so.
constexpr double kErrorClip = 2.0;

double time_step(double t_max) { return t_max > 240 ? 60 : t_max > 120 ? 30 : t_max > 40 ? 10 : 5; }
}  // namespace

bool write_flight_plot(const std::string& path, const control::Mission& mission, const PlotInput& in) {
  const int w = 1400, h = 1080;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::vector<PlotSample>& samples = in.samples;
  label(img, in.title, cv::Point(20, 24), 0.55);

  // --- left: x-y, the hold from above ---
  const Eigen::Vector3d lo = in.hold_min, hi = in.hold_max;
  const cv::Rect xy_area(70, 75, 620, 500);
  const double s = std::min(xy_area.width / (hi.x() - lo.x()), xy_area.height / (hi.y() - lo.y()));
  const int xy_h = static_cast<int>((hi.y() - lo.y()) * s);
  auto to_xy = [&](double x, double y) {
    return cv::Point(xy_area.x + static_cast<int>((x - lo.x()) * s),
                     xy_area.y + xy_h - static_cast<int>((y - lo.y()) * s));
  };
  for (double gx = lo.x(); gx <= hi.x() + 1e-9; gx += 1.0) cv::line(img, to_xy(gx, lo.y()), to_xy(gx, hi.y()), kGrid);
  for (double gy = lo.y(); gy <= hi.y() + 1e-9; gy += 1.0) cv::line(img, to_xy(lo.x(), gy), to_xy(hi.x(), gy), kGrid);
  for (double gx = lo.x(); gx <= hi.x() + 1e-9; gx += 2.0) label(img, num(gx), to_xy(gx, lo.y()) + cv::Point(-6, 18), 0.4);
  for (double gy = lo.y(); gy <= hi.y() + 1e-9; gy += 2.0) label(img, num(gy), to_xy(lo.x(), gy) + cv::Point(-28, 5), 0.4);
  label(img, "x [m]", to_xy(hi.x(), lo.y()) + cv::Point(14, 5), 0.45);
  label(img, "y [m]", to_xy(lo.x(), hi.y()) + cv::Point(-62, -8), 0.45);
  cv::rectangle(img, to_xy(lo.x(), hi.y()), to_xy(hi.x(), lo.y()), kText, 2);
  const double m = in.fence_margin;
  if (m > 0) {
    cv::rectangle(img, to_xy(lo.x() + m, hi.y() - m), to_xy(hi.x() - m, lo.y() + m), cv::Scalar(150, 150, 150), 1,
                  cv::LINE_AA);
  }
  label(img, "x-y: the hold from above (1 m grid; grey: geofence)", cv::Point(xy_area.x, 58), 0.55);

  cv::Point prev = to_xy(in.start_x, in.start_y);
  for (std::size_t i = 0; i < mission.waypoints.size(); ++i) {
    const auto& wp = mission.waypoints[i];
    const cv::Point p = to_xy(wp.x, wp.y);
    cv::line(img, prev, p, kPlan, 1, cv::LINE_AA);
    cv::circle(img, p, 6, kPlan, wp.capture ? cv::FILLED : 2, cv::LINE_AA);
    label(img, std::to_string(i), p + cv::Point(8, -8), 0.45);
    prev = p;
  }
  for (std::size_t i = 1; i < samples.size(); ++i) {
    cv::line(img, to_xy(samples[i - 1].estimate.x(), samples[i - 1].estimate.y()),
             to_xy(samples[i].estimate.x(), samples[i].estimate.y()), kEstimate, 1, cv::LINE_AA);
  }
  for (std::size_t i = 1; i < samples.size(); ++i) {
    cv::line(img, to_xy(samples[i - 1].truth.x(), samples[i - 1].truth.y()),
             to_xy(samples[i].truth.x(), samples[i].truth.y()), kFlown, 2, cv::LINE_AA);
  }
  for (const auto& e : in.events) {
    if (e.kind == control::EventKind::capture_request) {
      cv::drawMarker(img, to_xy(e.position.x(), e.position.y()), cv::Scalar(0, 140, 255), cv::MARKER_STAR, 14, 1);
    }
  }
  for (const auto& c : in.collisions) {
    cv::drawMarker(img, to_xy(c.position.x(), c.position.y()), cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 18, 2);
  }

  // --- right: z against time ---
  const cv::Rect zt_box(790, 75, 570, xy_h);
  const double t_max = std::max(1.0, samples.empty() ? 1.0 : samples.back().t);
  const double t_step = time_step(t_max);
  double z_max = 1.0;
  for (const auto& smp : samples) z_max = std::max({z_max, smp.truth.z(), smp.reference.z()});
  for (const auto& wp : mission.waypoints) z_max = std::max(z_max, wp.z);
  z_max = std::ceil(z_max + 0.5);
  auto to_zt = [&](double t, double z) {
    return cv::Point(zt_box.x + static_cast<int>(t / t_max * zt_box.width),
                     zt_box.y + zt_box.height - static_cast<int>(std::clamp(z, 0.0, z_max) / z_max * zt_box.height));
  };
  shade_phases(img, zt_box, samples, t_max);
  const double z_step = z_max > 8 ? 2.0 : 1.0;
  for (double gz = 0; gz <= z_max + 1e-9; gz += z_step) {
    cv::line(img, to_zt(0, gz), to_zt(t_max, gz), kGrid);
    label(img, num(gz), to_zt(0, gz) + cv::Point(-24, 5), 0.4);
  }
  for (double gt = 0; gt <= t_max + 1e-9; gt += t_step) {
    cv::line(img, to_zt(gt, 0), to_zt(gt, z_max), kGrid);
    label(img, num(gt), to_zt(gt, 0) + cv::Point(-8, 18), 0.4);
  }
  label(img, "t [s]", cv::Point(zt_box.x + zt_box.width - 40, zt_box.y + zt_box.height + 36), 0.45);
  cv::rectangle(img, zt_box, kText, 1);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const auto& a = samples[i - 1];
    const auto& b = samples[i];
    cv::line(img, to_zt(a.t, a.reference.z()), to_zt(b.t, b.reference.z()), kRef, 1, cv::LINE_AA);
    cv::line(img, to_zt(a.t, a.estimate.z()), to_zt(b.t, b.estimate.z()), kEstimate, 1, cv::LINE_AA);
    cv::line(img, to_zt(a.t, a.truth.z()), to_zt(b.t, b.truth.z()), kFlown, 2, cv::LINE_AA);
  }
  for (const auto& e : in.events) {
    if (e.kind == control::EventKind::waypoint_reached && e.waypoint >= 0 &&
        e.waypoint < static_cast<int>(mission.waypoints.size())) {
      const auto& wp = mission.waypoints[static_cast<std::size_t>(e.waypoint)];
      cv::circle(img, to_zt(hal::to_seconds(e.t - in.start_ns), wp.z), 5, kPlan, 2, cv::LINE_AA);
    }
  }
  mark_spans(img, zt_box, in.spans, t_max, true);
  label(img, in.spans.empty() ? "height z [m] vs t [s] (shaded: flight phase)"
                              : "height z [m] vs t [s] (shaded: flight phase; dark red: faults)",
        cv::Point(zt_box.x, 58), 0.55);

  // --- legends ---
  const int legend_y = 75 + xy_h + 50;
  label(img, "red: plan (filled: capture)  blue: flown (truth)  orange: estimate  green: reference  *: capture  x: contact",
        cv::Point(20, legend_y), 0.5);
  label(img, in.legend, cv::Point(20, legend_y + 22), 0.5);
  {
    using P = control::FlightPhase;
    const std::pair<P, const char*> phases[] = {{P::taking_off, "take-off"},  {P::to_waypoint, "to waypoint"},
                                                {P::at_waypoint, "at waypoint"}, {P::landing, "landing"},
                                                {P::failsafe_land, "failsafe"},  {P::pilot_control, "pilot"}};
    int x = 20;
    label(img, "phases:", cv::Point(x, legend_y + 46), 0.45);
    x += 70;
    for (const auto& [p, name] : phases) {
      cv::rectangle(img, cv::Rect(x, legend_y + 34, 18, 14), phase_colour(p), cv::FILLED);
      cv::rectangle(img, cv::Rect(x, legend_y + 34, 18, 14), kGrid, 1);
      label(img, name, cv::Point(x + 24, legend_y + 46), 0.45);
      x += 130;
    }
  }

  // --- bottom: estimate minus truth against time, and the sources' health ---
  const cv::Rect err_box(190, legend_y + 90, 1170, 170);
  double e_max = 0.1, e_largest = 0;
  for (const auto& smp : samples) {
    const Eigen::Vector3d d = smp.estimate - smp.truth;
    e_largest = std::max({e_largest, d.head<2>().norm(), std::abs(d.z())});
  }
  e_max = std::min(std::ceil(std::max(e_max, e_largest) * 10.0) / 10.0, kErrorClip);
  const bool clipped = e_largest > e_max;
  auto to_et = [&](double t, double e) {
    return cv::Point(err_box.x + static_cast<int>(t / t_max * err_box.width),
                     err_box.y + err_box.height - static_cast<int>(std::min(e, e_max) / e_max * err_box.height));
  };
  shade_phases(img, err_box, samples, t_max);
  for (double ge = 0; ge <= e_max + 1e-9; ge += e_max / 4) {
    cv::line(img, to_et(0, ge), to_et(t_max, ge), kGrid);
    char b[16];
    std::snprintf(b, sizeof b, "%.3g", ge);
    label(img, b, to_et(0, ge) + cv::Point(-44, 5), 0.4);
  }
  label(img, "[m]", cv::Point(err_box.x - 90, err_box.y + err_box.height / 2), 0.45);
  for (double gt = 0; gt <= t_max + 1e-9; gt += t_step) cv::line(img, to_et(gt, 0), to_et(gt, e_max), kGrid);
  cv::rectangle(img, err_box, kText, 1);
  const cv::Scalar kErrXy(200, 90, 20), kErrZ(40, 40, 220), kInvalid(0, 0, 255), kClipped(200, 0, 200);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const auto& a = samples[i - 1];
    const auto& b = samples[i];
    const Eigen::Vector3d da = a.estimate - a.truth, db = b.estimate - b.truth;
    cv::line(img, to_et(a.t, da.head<2>().norm()), to_et(b.t, db.head<2>().norm()), kErrXy, 1, cv::LINE_AA);
    cv::line(img, to_et(a.t, std::abs(da.z())), to_et(b.t, std::abs(db.z())), kErrZ, 1, cv::LINE_AA);
    if (!b.position_valid) cv::line(img, to_et(b.t, e_max) + cv::Point(0, 2), to_et(b.t, e_max) + cv::Point(0, 8), kInvalid, 2);
    // A value beyond the scale: a magenta tick above the plot's top edge where it is cut.
    if (std::max(db.head<2>().norm(), std::abs(db.z())) > e_max) {
      cv::line(img, to_et(b.t, e_max) + cv::Point(0, -8), to_et(b.t, e_max) + cv::Point(0, -2), kClipped, 2);
    }
  }
  if (clipped) {
    char c[96];
    std::snprintf(c, sizeof c, "clipped at %.1f m (magenta above): largest %.2f m", e_max, e_largest);
    label(img, c, cv::Point(err_box.x + err_box.width - 420, err_box.y + 16), 0.45);
  }
  mark_spans(img, err_box, in.spans, t_max, false);
  label(img, in.error_title, cv::Point(20, err_box.y - 8), 0.5);

  // One row per source: green in use, red out, grey off (disabled by configuration).
  int row = 0;
  const int rows_y = err_box.y + err_box.height + 14;
  if (in.fusion) {
    for (int i = 0; i < estimation::fusion::kSourceCount; ++i) {
      const auto src = static_cast<estimation::fusion::Source>(i);
      const std::uint8_t bit = source_bit(src);
      const int y0 = rows_y + row * 24;
      label(img, estimation::fusion::to_string(src), cv::Point(40, y0 + 14), 0.45);
      cv::rectangle(img, cv::Rect(err_box.x, y0, err_box.width, 18), kGrid, 1);
      for (std::size_t k = 1; k < samples.size(); ++k) {
        const auto& smp = samples[k];
        const cv::Scalar c = (smp.sources_enabled & bit) == 0 ? kSourceOff
                             : (smp.sources_active & bit) != 0 ? kSourceIn
                                                               : kSourceOut;
        const int xa = err_box.x + static_cast<int>(samples[k - 1].t / t_max * err_box.width);
        const int xb = err_box.x + static_cast<int>(smp.t / t_max * err_box.width);
        cv::rectangle(img, cv::Point(xa, y0 + 2), cv::Point(std::max(xb, xa + 1), y0 + 16), c, cv::FILLED);
      }
      ++row;
    }
  }
  if (row == 0) {
    label(img, in.no_fusion_note.empty() ? "(no fusion sources)" : in.no_fusion_note, cv::Point(err_box.x, rows_y + 14), 0.5);
    row = 1;
  }
  const int axis_y = rows_y + row * 24 + 4;
  for (double gt = 0; gt <= t_max + 1e-9; gt += t_step) {
    const int x = err_box.x + static_cast<int>(gt / t_max * err_box.width);
    cv::line(img, cv::Point(x, axis_y - 4), cv::Point(x, axis_y + 2), kText);
    label(img, num(gt), cv::Point(x - 8, axis_y + 18), 0.4);
  }
  label(img, "t [s]   sources: green in use, red out (timeout, rejected, invalid), grey off",
        cv::Point(err_box.x, std::min(h - 8, axis_y + 40)), 0.45);
  return cv::imwrite(path, img);
}

PlotInput plot_input(const FlightResult& r, const SimFlightConfig& cfg) {
  PlotInput in;
  char b[256];
  std::snprintf(b, sizeof b, "fly_sim: estimator %s, seed %llu", to_string(r.estimator),
                static_cast<unsigned long long>(cfg.seed));
  in.title = b;
  std::snprintf(b, sizeof b, "tracking rms %.3f m, max %.3f m, %s, wall hits %d", r.tracking_rms, r.tracking_max,
                r.landed ? "landed" : "NOT landed", r.wall_collisions);
  in.legend = b;
  std::snprintf(b, sizeof b,
                "estimate - truth [m] vs t (%s): blue x-y (rms %.3f, max %.3f), red |z| (max %.3f); red ticks: position invalid",
                to_string(r.estimator), r.estimate_error_xy_rms, r.estimate_error_xy_max, r.estimate_error_z_max);
  in.error_title = b;
  in.hold_min = cfg.vehicle.hold.min;
  in.hold_max = cfg.vehicle.hold.max;
  in.fence_margin = cfg.executive.failsafe.fence.margin;
  in.start_x = cfg.start_x;
  in.start_y = cfg.start_y;
  in.start_ns = r.start_ns;
  in.events = r.events;
  in.collisions = r.collision_list;
  in.fusion = r.estimator == Estimator::fusion;
  in.no_fusion_note = "(no fusion: the controller flew on truth plus noise)";
  std::uint8_t enabled = 0;
  for (int i = 0; i < estimation::fusion::kSourceCount; ++i) {
    if (r.sources[static_cast<std::size_t>(i)].enabled) enabled |= source_bit(static_cast<estimation::fusion::Source>(i));
  }
  in.samples.reserve(r.samples.size());
  for (const FlightSample& s : r.samples) {
    PlotSample p;
    p.t = s.t;
    p.truth = s.truth;
    p.estimate = s.estimate;
    p.reference = s.reference;
    p.phase = s.phase;
    p.position_valid = s.position_valid;
    p.sources_enabled = enabled;
    p.sources_active = s.sources;
    in.samples.push_back(p);
  }
  return in;
}

bool write_flight_plot(const std::string& path, const control::Mission& mission, const FlightResult& r,
                       const SimFlightConfig& cfg) {
  return write_flight_plot(path, mission, plot_input(r, cfg));
}

}  // namespace firmware::sim
