#include "firmware/sim/flight_plot.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace firmware::sim {

namespace {
const cv::Scalar kPlan(40, 40, 220);     // red: the plan
const cv::Scalar kFlown(200, 90, 20);    // blue: the flown truth
const cv::Scalar kRef(60, 160, 60);      // green: the reference
const cv::Scalar kGrid(220, 220, 220);
const cv::Scalar kText(30, 30, 30);

void label(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.5) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, kText, 1, cv::LINE_AA);
}
}  // namespace

bool write_flight_plot(const std::string& path, const control::Mission& mission, const FlightResult& r,
                       const SimFlightConfig& cfg) {
  const int w = 1400, h = 1010;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));

  // --- left: x-y, the hold from above ---
  const Eigen::Vector3d lo = cfg.vehicle.hold.min, hi = cfg.vehicle.hold.max;
  const cv::Rect xy_box(60, 50, 620, 540);
  const double sx = xy_box.width / (hi.x() - lo.x()), sy = xy_box.height / (hi.y() - lo.y());
  const double s = std::min(sx, sy);
  auto to_xy = [&](double x, double y) {
    return cv::Point(xy_box.x + static_cast<int>((x - lo.x()) * s),
                     xy_box.y + static_cast<int>((hi.y() - lo.y()) * s) - static_cast<int>((y - lo.y()) * s));
  };
  for (double gx = lo.x(); gx <= hi.x() + 1e-9; gx += 1.0) cv::line(img, to_xy(gx, lo.y()), to_xy(gx, hi.y()), kGrid);
  for (double gy = lo.y(); gy <= hi.y() + 1e-9; gy += 1.0) cv::line(img, to_xy(lo.x(), gy), to_xy(hi.x(), gy), kGrid);
  cv::rectangle(img, to_xy(lo.x(), hi.y()), to_xy(hi.x(), lo.y()), kText, 2);
  const double m = cfg.executive.failsafe.fence.margin;
  cv::rectangle(img, to_xy(lo.x() + m, hi.y() - m), to_xy(hi.x() - m, lo.y() + m), cv::Scalar(150, 150, 150), 1,
                cv::LINE_AA);
  label(img, "x-y (hold from above, 1 m grid; grey: geofence)", cv::Point(xy_box.x, 30), 0.6);

  cv::Point prev = to_xy(cfg.start_x, cfg.start_y);
  for (std::size_t i = 0; i < mission.waypoints.size(); ++i) {
    const auto& wp = mission.waypoints[i];
    const cv::Point p = to_xy(wp.x, wp.y);
    cv::line(img, prev, p, kPlan, 1, cv::LINE_AA);
    cv::circle(img, p, 6, kPlan, wp.capture ? cv::FILLED : 2, cv::LINE_AA);
    label(img, std::to_string(i), p + cv::Point(8, -8), 0.45);
    prev = p;
  }
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    cv::line(img, to_xy(r.samples[i - 1].truth.x(), r.samples[i - 1].truth.y()),
             to_xy(r.samples[i].truth.x(), r.samples[i].truth.y()), kFlown, 2, cv::LINE_AA);
  }
  for (const auto& e : r.events) {
    if (e.kind == control::EventKind::CaptureRequest) {
      cv::drawMarker(img, to_xy(e.position.x(), e.position.y()), cv::Scalar(0, 140, 255), cv::MARKER_STAR, 14, 1);
    }
  }
  for (const auto& c : r.collision_list) {
    cv::drawMarker(img, to_xy(c.position.x(), c.position.y()), cv::Scalar(0, 0, 255), cv::MARKER_TILTED_CROSS, 18, 2);
  }

  // --- right: z against time ---
  const cv::Rect zt_box(760, 50, 600, 540);
  const double t_max = std::max(1.0, r.samples.empty() ? 1.0 : r.samples.back().t);
  double z_max = 1.0;
  for (const auto& smp : r.samples) z_max = std::max({z_max, smp.truth.z(), smp.reference.z()});
  for (const auto& wp : mission.waypoints) z_max = std::max(z_max, wp.z);
  z_max = std::ceil(z_max + 0.5);
  auto to_zt = [&](double t, double z) {
    return cv::Point(zt_box.x + static_cast<int>(t / t_max * zt_box.width),
                     zt_box.y + zt_box.height - static_cast<int>(z / z_max * zt_box.height));
  };
  for (double gz = 0; gz <= z_max + 1e-9; gz += 1.0) {
    cv::line(img, to_zt(0, gz), to_zt(t_max, gz), kGrid);
    label(img, std::to_string(static_cast<int>(gz)), to_zt(0, gz) + cv::Point(-22, 5), 0.45);
  }
  const double t_step = t_max > 120 ? 30 : 10;
  for (double gt = 0; gt <= t_max + 1e-9; gt += t_step) {
    cv::line(img, to_zt(gt, 0), to_zt(gt, z_max), kGrid);
    label(img, std::to_string(static_cast<int>(gt)), to_zt(gt, 0) + cv::Point(-8, 20), 0.45);
  }
  cv::rectangle(img, zt_box, kText, 1);
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    const auto& a = r.samples[i - 1];
    const auto& b = r.samples[i];
    cv::line(img, to_zt(a.t, a.reference.z()), to_zt(b.t, b.reference.z()), kRef, 1, cv::LINE_AA);
    cv::line(img, to_zt(a.t, a.truth.z()), to_zt(b.t, b.truth.z()), kFlown, 2, cv::LINE_AA);
  }
  for (const auto& e : r.events) {
    if (e.kind == control::EventKind::WaypointReached && e.waypoint >= 0) {
      const auto& wp = mission.waypoints[static_cast<std::size_t>(e.waypoint)];
      cv::circle(img, to_zt(hal::to_seconds(e.t - r.start_ns), wp.z), 5, kPlan, 2, cv::LINE_AA);
    }
  }
  label(img, "z [m] vs t [s]", cv::Point(zt_box.x, 30), 0.6);

  // --- bottom: estimate minus truth against time, and the sources in use ---
  const cv::Rect err_box(190, 650, 1170, 190);
  double e_max = 0.1;
  for (const auto& smp : r.samples) e_max = std::max(e_max, (smp.estimate - smp.truth).norm());
  e_max = std::min(std::ceil(e_max * 10.0) / 10.0, 2.0);
  auto to_et = [&](double t, double e) {
    return cv::Point(err_box.x + static_cast<int>(t / t_max * err_box.width),
                     err_box.y + err_box.height - static_cast<int>(std::min(e, e_max) / e_max * err_box.height));
  };
  for (double ge = 0; ge <= e_max + 1e-9; ge += e_max / 4) {
    cv::line(img, to_et(0, ge), to_et(t_max, ge), kGrid);
    char b[16];
    std::snprintf(b, sizeof b, "%.3g", ge);
    label(img, b, to_et(0, ge) + cv::Point(-44, 5), 0.4);
  }
  for (double gt = 0; gt <= t_max + 1e-9; gt += t_step) cv::line(img, to_et(gt, 0), to_et(gt, e_max), kGrid);
  cv::rectangle(img, err_box, kText, 1);
  const cv::Scalar kErrXy(200, 90, 20), kErrZ(40, 40, 220), kInvalid(0, 0, 255);
  for (std::size_t i = 1; i < r.samples.size(); ++i) {
    const auto& a = r.samples[i - 1];
    const auto& b = r.samples[i];
    const Eigen::Vector3d da = a.estimate - a.truth, db = b.estimate - b.truth;
    cv::line(img, to_et(a.t, da.head<2>().norm()), to_et(b.t, db.head<2>().norm()), kErrXy, 1, cv::LINE_AA);
    cv::line(img, to_et(a.t, std::abs(da.z())), to_et(b.t, std::abs(db.z())), kErrZ, 1, cv::LINE_AA);
    if (!b.position_valid) cv::line(img, to_et(b.t, e_max) + cv::Point(0, 2), to_et(b.t, e_max) + cv::Point(0, 8), kInvalid, 2);
  }
  char etitle[200];
  std::snprintf(etitle, sizeof etitle,
                "estimate - truth [m] vs t (%s): blue x-y (rms %.3f, max %.3f), red |z| (max %.3f); red ticks: position invalid",
                to_string(r.estimator), r.estimate_error_xy_rms, r.estimate_error_xy_max, r.estimate_error_z_max);
  label(img, etitle, cv::Point(60, err_box.y - 8), 0.5);

  // One row per source the fusion had enabled: filled where it was in use.
  int row = 0;
  for (int i = 0; i < estimation::fusion::kSourceCount; ++i) {
    const auto src = static_cast<estimation::fusion::Source>(i);
    if (r.estimator != Estimator::fusion || !r.sources[static_cast<std::size_t>(i)].enabled) continue;
    const int y0 = err_box.y + err_box.height + 18 + row * 26;
    label(img, estimation::fusion::to_string(src), cv::Point(60, y0 + 14), 0.45);
    const int x_left = err_box.x, width = err_box.width;
    cv::rectangle(img, cv::Rect(x_left, y0, width, 18), kGrid, 1);
    for (std::size_t k = 1; k < r.samples.size(); ++k) {
      if ((r.samples[k].sources & source_bit(src)) == 0) continue;
      const int xa = x_left + static_cast<int>(r.samples[k - 1].t / t_max * width);
      const int xb = x_left + static_cast<int>(r.samples[k].t / t_max * width);
      cv::rectangle(img, cv::Point(xa, y0 + 2), cv::Point(std::max(xb, xa + 1), y0 + 16), kRef, cv::FILLED);
    }
    ++row;
  }
  if (row == 0) label(img, "(no fusion: the controller flew on truth plus noise)", cv::Point(err_box.x, err_box.y + err_box.height + 32), 0.5);

  char legend[256];
  std::snprintf(legend, sizeof legend,
                "red: plan (filled: capture)  blue: flown (truth)  green: reference   tracking rms %.3f m, max %.3f m,"
                " %s, wall hits %d",
                r.tracking_rms, r.tracking_max, r.landed ? "landed" : "NOT landed", r.wall_collisions);
  label(img, legend, cv::Point(60, 625), 0.5);
  return cv::imwrite(path, img);
}

}  // namespace firmware::sim
