#include "firmware/tools/survey_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "hal/kit/angles.hpp"
#include "hal/kit/appendf.hpp"
#include "payload/catalog/pgm.hpp"
#include "payload/catalog/png.hpp"

namespace firmware::tools {
namespace {

namespace cat = payload::catalog;
using hal::kit::Errc;
using hal::kit::Error;

using hal::kit::appendf;

std::string escape(std::string_view s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

double sigma(const Eigen::Matrix4d& c, int i) { return std::sqrt(std::max(0.0, c(i, i))); }

std::string image_href(const SurveyReport& r, std::int64_t id) {
  return r.image_dir + "/" + std::to_string(id) + ".png";
}

// The hold's floor from above: x to the right, y up; kScale px per metre.
struct View {
  static constexpr double kScale = 40.0, kMargin = 30.0;
  Eigen::Vector2d min, max;
  double x(double wx) const { return kMargin + (wx - min.x()) * kScale; }
  double y(double wy) const { return kMargin + (max.y() - wy) * kScale; }
  double width() const { return 2 * kMargin + (max.x() - min.x()) * kScale; }
  double height() const { return 2 * kMargin + (max.y() - min.y()) * kScale; }
};

void polyline(std::string& out, const View& v, const std::vector<Eigen::Vector2d>& pts, const char* cls) {
  if (pts.size() < 2) return;
  appendf(out, "<polyline class=\"%s\" points=\"", cls);
  for (const auto& p : pts) appendf(out, "%.1f,%.1f ", v.x(p.x()), v.y(p.y()));
  out += "\"/>\n";
}

void hold_svg(std::string& out, const SurveyReport& r) {
  const View v{r.hold_min, r.hold_max};
  appendf(out, "<svg id=\"hold\" xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">\n",
          v.width(), v.height(), v.width(), v.height());
  appendf(out, "<rect class=\"hold\" x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\"/>\n", v.x(v.min.x()),
          v.y(v.max.y()), v.x(v.max.x()) - v.x(v.min.x()), v.y(v.min.y()) - v.y(v.max.y()));
  for (double gx = std::ceil(v.min.x()); gx <= v.max.x(); gx += 1.0) {
    appendf(out, "<line class=\"grid\" x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", v.x(gx), v.y(v.min.y()), v.x(gx),
            v.y(v.max.y()));
    if (std::fmod(gx, 5.0) == 0.0) {
      appendf(out, "<text class=\"axis\" x=\"%.1f\" y=\"%.1f\">%.0f</text>\n", v.x(gx), v.y(v.min.y()) + 16, gx);
    }
  }
  for (double gy = std::ceil(v.min.y()); gy <= v.max.y(); gy += 1.0) {
    appendf(out, "<line class=\"grid\" x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", v.x(v.min.x()), v.y(gy),
            v.x(v.max.x()), v.y(gy));
    if (std::fmod(gy, 5.0) == 0.0) {
      appendf(out, "<text class=\"axis\" x=\"%.1f\" y=\"%.1f\">%.0f</text>\n", v.x(v.min.x()) - 22, v.y(gy) + 4, gy);
    }
  }
  if (r.camera) {
    const cat::HoldBox box = hold_box(r);
    for (const cat::CatalogEntry& e : r.captures) {
      for (const cat::SurfaceFootprint& f : cat::hold_footprints(*r.camera, cat::body_pose(e.record), box)) {
        if (f.surface == cat::Surface::floor) {
          // Only the floor inside the hold: beyond its walls the camera sees the walls.
          out += "<polygon class=\"footprint\" points=\"";
          for (const auto& p : f.polygon) appendf(out, "%.1f,%.1f ", v.x(p.x()), v.y(p.y()));
          out += "\"/>\n";
        } else if (cat::is_wall(f.surface)) {
          // A bar along the wall, as far along it as the image shows it.
          double a0 = f.polygon.front().x(), a1 = a0, z0 = f.polygon.front().y(), z1 = z0;
          for (const auto& p : f.polygon) {
            a0 = std::min(a0, p.x());
            a1 = std::max(a1, p.x());
            z0 = std::min(z0, p.y());
            z1 = std::max(z1, p.y());
          }
          const Eigen::Vector3d p0 = cat::surface_point(box, f.surface, {a0, 0.0});
          const Eigen::Vector3d p1 = cat::surface_point(box, f.surface, {a1, 0.0});
          appendf(out, "<a class=\"wall-seen\" href=\"#wall-%s\"><line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>",
                  cat::surface_name(f.surface), v.x(p0.x()), v.y(p0.y()), v.x(p1.x()), v.y(p1.y()));
          appendf(out, "<title>image %lld on the %s wall: %s %.2f to %.2f m, z %.2f to %.2f m, %.2f m^2</title></a>\n",
                  static_cast<long long>(e.id), cat::surface_name(f.surface), cat::first_axis(f.surface), a0, a1, z0,
                  z1, f.area);
        }
      }
    }
  }
  polyline(out, v, r.planned, "planned");
  for (const auto& p : r.planned) appendf(out, "<circle class=\"waypoint\" cx=\"%.1f\" cy=\"%.1f\" r=\"4\"/>\n", v.x(p.x()), v.y(p.y()));
  polyline(out, v, r.flown, "flown");
  for (const cat::CatalogEntry& e : r.captures) {
    const auto& c = e.record;
    appendf(out, "<a class=\"marker\" href=\"%s\"><circle cx=\"%.1f\" cy=\"%.1f\" r=\"7\"/>", escape(image_href(r, e.id)).c_str(),
            v.x(c.position.x()), v.y(c.position.y()));
    appendf(out, "<text x=\"%.1f\" y=\"%.1f\">%lld</text>", v.x(c.position.x()) + 9, v.y(c.position.y()) - 9,
            static_cast<long long>(e.id));
    appendf(out,
            "<title>image %lld: x %.3f y %.3f z %.3f m, yaw %.1f deg; sigma x %.3f y %.3f z %.3f m, yaw %.2f deg</title></a>\n",
            static_cast<long long>(e.id), c.position.x(), c.position.y(), c.position.z(), hal::kit::rad_to_deg(c.yaw),
            sigma(c.covariance, 0), sigma(c.covariance, 1), sigma(c.covariance, 2),
            hal::kit::rad_to_deg(sigma(c.covariance, 3)));
  }
  out += "</svg>\n";
}

// A wall's elevation, seen from inside the hold: its length across, the floor at the bottom; kScale px per metre.
struct WallView {
  static constexpr double kScale = 20.0, kMargin = 30.0;
  double a_min = 0, a_max = 0, top = 0;
  bool increasing = true;  // the along coordinate grows to the right
  double x(double a) const { return kMargin + (increasing ? a - a_min : a_max - a) * kScale; }
  double y(double z) const { return kMargin + (top - z) * kScale; }
  double width() const { return 2 * kMargin + (a_max - a_min) * kScale; }
  double height() const { return 2 * kMargin + top * kScale; }
};

void walls(std::string& out, const SurveyReport& r) {
  if (!r.camera) return;
  const cat::HoldBox box = hold_box(r);
  // Each image's footprints, once.
  std::vector<std::vector<cat::SurfaceFootprint>> prints;
  for (const cat::CatalogEntry& e : r.captures) prints.push_back(cat::hold_footprints(*r.camera, cat::body_pose(e.record), box));
  out += "<h2 id=\"walls\">The walls</h2>\n";
  std::string unseen;
  // Around the hold, each as it is seen from inside: the south wall (x = min) has y growing to the right, the
  // west wall (y = max) x, the north wall y falling, the east wall x falling.
  constexpr cat::Surface kOrder[] = {cat::Surface::south, cat::Surface::west, cat::Surface::north, cat::Surface::east};
  for (const cat::Surface wall : kOrder) {
    std::size_t shown = 0;
    for (const auto& p : prints) {
      for (const auto& f : p) shown += f.surface == wall ? 1 : 0;
    }
    if (shown == 0) {
      unseen += unseen.empty() ? "" : ", ";
      unseen += cat::surface_name(wall);
      continue;
    }
    const auto [lo, hi] = cat::surface_extent(box, wall);
    WallView v;
    v.a_min = lo.x();
    v.a_max = hi.x();
    v.top = hi.y();
    v.increasing = wall == cat::Surface::south || wall == cat::Surface::west;
    const char* axis = cat::first_axis(wall);
    const double at = wall == cat::Surface::south ? box.min.x()
                      : wall == cat::Surface::north ? box.max.x()
                      : wall == cat::Surface::east  ? box.min.y()
                                                    : box.max.y();
    appendf(out, "<h3>The %s wall (%s = %g), seen from inside: %s from %g on the left to %g on the right, z up</h3>\n",
            cat::surface_name(wall), wall == cat::Surface::south || wall == cat::Surface::north ? "x" : "y", at, axis,
            v.increasing ? lo.x() : hi.x(), v.increasing ? hi.x() : lo.x());
    appendf(out,
            "<svg id=\"wall-%s\" class=\"wall\" xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
            "viewBox=\"0 0 %.0f %.0f\">\n",
            cat::surface_name(wall), v.width(), v.height(), v.width(), v.height());
    appendf(out, "<rect class=\"hold\" x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\"/>\n",
            std::min(v.x(lo.x()), v.x(hi.x())), v.y(hi.y()), std::abs(v.x(hi.x()) - v.x(lo.x())), v.y(lo.y()) - v.y(hi.y()));
    for (double a = std::ceil(lo.x()); a <= hi.x(); a += 1.0) {
      appendf(out, "<line class=\"grid\" x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", v.x(a), v.y(lo.y()), v.x(a),
              v.y(hi.y()));
      if (std::fmod(a, 5.0) == 0.0) {
        appendf(out, "<text class=\"axis\" x=\"%.1f\" y=\"%.1f\">%.0f</text>\n", v.x(a) - 4, v.y(lo.y()) + 16, a);
      }
    }
    for (double z = std::ceil(lo.y()); z <= hi.y(); z += 1.0) {
      appendf(out, "<line class=\"grid\" x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", v.x(lo.x()), v.y(z),
              v.x(hi.x()), v.y(z));
      if (std::fmod(z, 5.0) == 0.0) {
        appendf(out, "<text class=\"axis\" x=\"%.1f\" y=\"%.1f\">%.0f</text>\n", v.kMargin - 22, v.y(z) + 4, z);
      }
    }
    for (std::size_t i = 0; i < r.captures.size(); ++i) {
      const cat::CatalogEntry& e = r.captures[i];
      for (const cat::SurfaceFootprint& f : prints[i]) {
        if (f.surface != wall) continue;
        Eigen::Vector2d middle = Eigen::Vector2d::Zero();
        for (const auto& p : f.polygon) middle += p / static_cast<double>(f.polygon.size());
        appendf(out, "<a class=\"wall-marker\" href=\"%s\"><polygon class=\"wall-footprint\" points=\"",
                escape(image_href(r, e.id)).c_str());
        for (const auto& p : f.polygon) appendf(out, "%.1f,%.1f ", v.x(p.x()), v.y(p.y()));
        appendf(out, "\"/><text x=\"%.1f\" y=\"%.1f\">%lld</text>", v.x(middle.x()) - 4, v.y(middle.y()) + 4,
                static_cast<long long>(e.id));
        appendf(out, "<title>image %lld on the %s wall: %.2f m^2 around %s %.2f m, z %.2f m; taken from x %.3f y %.3f z %.3f m</title></a>\n",
                static_cast<long long>(e.id), cat::surface_name(wall), f.area, axis, middle.x(), middle.y(),
                e.record.position.x(), e.record.position.y(), e.record.position.z());
      }
    }
    out += "</svg>\n";
  }
  if (unseen.size() == 0) return;
  appendf(out, "<p class=\"unseen\">No image shows the %s wall%s.</p>\n", unseen.c_str(),
          unseen.find(',') == std::string::npos ? "" : "s");
}

void captures_table(std::string& out, const SurveyReport& r) {
  out += "<table id=\"captures\">\n<tr><th>image</th><th>id</th><th>t [s]</th><th>mission</th><th>item</th>"
         "<th>x</th><th>y</th><th>z</th><th>roll</th><th>pitch</th><th>yaw [deg]</th>"
         "<th>&sigma;x</th><th>&sigma;y</th><th>&sigma;z [m]</th><th>&sigma;yaw [deg]</th><th>valid</th>"
         "<th>sources</th><th>exposure [ms]</th><th>gain</th><th>frame</th><th>file</th></tr>\n";
  for (std::size_t i = 0; i < r.captures.size(); ++i) {
    const cat::CatalogEntry& e = r.captures[i];
    const auto& c = e.record;
    const std::string href = escape(image_href(r, e.id));
    const char* check = r.capture_ok.size() == r.captures.size() ? (r.capture_ok[i] ? "checksum ok" : "BAD") : "";
    appendf(out, "<tr id=\"image-%lld\"><td><a href=\"%s\"><img src=\"%s\" width=\"120\" alt=\"image %lld\"></a></td>",
            static_cast<long long>(e.id), href.c_str(), href.c_str(), static_cast<long long>(e.id));
    appendf(out, "<td>%lld</td><td>%.3f</td><td>%s</td><td>%d</td>", static_cast<long long>(e.id),
            static_cast<double>(c.t) * 1e-9, escape(c.mission.view()).c_str(), c.item);
    appendf(out, "<td>%.3f</td><td>%.3f</td><td>%.3f</td><td>%.2f</td><td>%.2f</td><td>%.2f</td>", c.position.x(),
            c.position.y(), c.position.z(), hal::kit::rad_to_deg(c.roll), hal::kit::rad_to_deg(c.pitch),
            hal::kit::rad_to_deg(c.yaw));
    appendf(out, "<td>%.3f</td><td>%.3f</td><td>%.3f</td><td>%.2f</td><td>%s</td>", sigma(c.covariance, 0),
            sigma(c.covariance, 1), sigma(c.covariance, 2), hal::kit::rad_to_deg(sigma(c.covariance, 3)),
            c.position_valid ? "yes" : "NO");
    appendf(out, "<td>%s</td><td>%.2f</td><td>%d</td><td>%u</td><td>%s %s</td></tr>\n",
            escape(c.sources.view()).c_str(), static_cast<double>(c.exposure_ns) * 1e-6, c.gain, c.sequence,
            escape(e.file).c_str(), check);
  }
  out += "</table>\n";
}

void health(std::string& out, const SurveyReport& r) {
  out += "<table id=\"sources\">\n<tr><th>source</th><th>in use</th><th>dropouts</th><th>out because</th><th>over the flight</th></tr>\n";
  constexpr double kWidth = 480.0;
  for (const SourceHealth& s : r.sources) {
    const double total = s.in_use_s + s.out_s;
    appendf(out, "<tr><td>%s</td>", escape(s.name).c_str());
    if (!s.enabled) {
      out += "<td>disabled</td><td></td><td></td><td></td></tr>\n";
      continue;
    }
    if (!s.note.empty()) {
      appendf(out, "<td>%s</td><td></td><td></td><td></td></tr>\n", escape(s.note).c_str());
      continue;
    }
    appendf(out, "<td>%.0f %% (%.1f s)</td><td>%u</td><td>%s</td>", total > 0 ? 100.0 * s.in_use_s / total : 0.0,
            s.in_use_s, s.dropouts, escape(s.out_reasons).c_str());
    appendf(out, "<td><svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"12\"><rect class=\"out\" width=\"%.0f\" height=\"12\"/>",
            kWidth, kWidth);
    const double d = r.duration_s > 0 ? r.duration_s : 1.0;
    for (const auto& [a, b] : s.in_use) {
      appendf(out, "<rect class=\"in\" x=\"%.1f\" width=\"%.1f\" height=\"12\"/>", std::clamp(a / d, 0.0, 1.0) * kWidth,
              std::max(0.5, (std::clamp(b / d, 0.0, 1.0) - std::clamp(a / d, 0.0, 1.0)) * kWidth));
    }
    out += "</svg></td></tr>\n";
  }
  out += "</table>\n";
}

}  // namespace

cat::HoldBox hold_box(const SurveyReport& r) {
  cat::HoldBox b;
  b.min = Eigen::Vector3d(r.hold_min.x(), r.hold_min.y(), 0.0);
  b.max = Eigen::Vector3d(r.hold_max.x(), r.hold_max.y(), r.ceiling);
  return b;
}

std::string survey_report_html(const SurveyReport& r) {
  std::string out;
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  appendf(out, "<title>%s</title>\n", escape(r.title).c_str());
  out += "<style>\n"
         "body{font-family:sans-serif;margin:1.5em;color:#222}\n"
         "table{border-collapse:collapse;font-size:13px;margin:1em 0}\n"
         "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}\n"
         "th{background:#eee}\n"
         ".hold{fill:#fafaf5;stroke:#333;stroke-width:2}\n"
         ".grid{stroke:#e4e4e4;stroke-width:1}\n"
         ".axis{font-size:11px;fill:#666}\n"
         ".footprint{fill:#f0a020;fill-opacity:0.12;stroke:#d08000;stroke-width:1}\n"
         ".planned{fill:none;stroke:#d02020;stroke-width:2;stroke-dasharray:6 4}\n"
         ".waypoint{fill:#d02020}\n"
         ".flown{fill:none;stroke:#2050d0;stroke-width:1.5}\n"
         ".marker circle{fill:#20a040;stroke:#fff;stroke-width:2}\n"
         ".marker text{font-size:12px;font-weight:bold;fill:#106020}\n"
         ".wall-seen line{stroke:#d08000;stroke-width:6;stroke-opacity:0.6}\n"
         ".wall-footprint{fill:#f0a020;fill-opacity:0.18;stroke:#d08000;stroke-width:1}\n"
         ".wall-marker text{font-size:12px;font-weight:bold;fill:#805000}\n"
         ".in{fill:#30a050}\n.out{fill:#ddd}\n"
         "</style>\n</head>\n<body>\n";
  appendf(out, "<h1>%s</h1>\n<p>%s</p>\n", escape(r.title).c_str(), escape(r.subtitle).c_str());
  appendf(out, "<h2>The hold from above</h2>\n<p>%zu image(s). Red dashed: the plan; blue: %s; orange: each image's "
          "floor footprint, inside the hold; an orange bar along a wall: an image shows that wall there (its elevation is under "
          "<a href=\"#walls\">The walls</a>); green: an image (its pose and sigma on hover; click to open it). x to the right "
          "(north), y up (west), metres.</p>\n",
          r.captures.size(), escape(r.flown_label).c_str());
  hold_svg(out, r);
  walls(out, r);
  out += "<h2>Captures</h2>\n";
  captures_table(out, r);
  out += "<h2>The sources' health</h2>\n";
  health(out, r);
  out += "</body>\n</html>\n";
  return out;
}

hal::kit::Status write_survey_report(const std::string& html_path, const std::string& catalog_dir,
                                     const SurveyReport& r) {
  namespace fs = std::filesystem;
  const fs::path images = fs::path(html_path).parent_path() / r.image_dir;
  std::error_code ec;
  fs::create_directories(images, ec);
  if (ec) return Error{Errc::io, images.string(), 0, "cannot make the folder: " + ec.message()};
  for (const cat::CatalogEntry& e : r.captures) {
    const fs::path pgm_path = fs::path(catalog_dir) / e.file;
    const std::uintmax_t size = fs::file_size(pgm_path, ec);
    if (ec) return Error{Errc::io, pgm_path.string(), 0, "cannot read the image: " + ec.message()};
    std::ifstream in(pgm_path, std::ios::binary);
    std::string bytes(static_cast<std::size_t>(size), '\0');
    if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) {
      return Error{Errc::io, pgm_path.string(), 0, "cannot read the image"};
    }
    auto pgm = cat::parse_pgm(bytes);
    if (!pgm) return Error{Errc::invalid_data, pgm_path.string(), 0, pgm.error().message()};
    const std::string png =
        cat::encode_grey_png(cat::GreyImageView{pgm->pixels.data(), pgm->width, pgm->height, pgm->width});
    const fs::path png_path = images / (std::to_string(e.id) + ".png");
    std::ofstream o(png_path, std::ios::binary | std::ios::trunc);
    o << png;
    o.close();
    if (!o) return Error{Errc::io, png_path.string(), 0, "cannot write the image"};
  }
  std::ofstream h(html_path, std::ios::binary | std::ios::trunc);
  h << survey_report_html(r);
  h.close();
  if (!h) return Error{Errc::io, html_path, 0, "cannot write the report"};
  return {};
}

hal::kit::Result<SurveyReport> survey_from_catalog(const cat::ImageCatalog& catalog, const cat::DownCamera& camera) {
  auto rows = catalog.list();
  if (!rows) return rows.error();
  SurveyReport r;
  r.title = "Survey: " + catalog.folder();
  r.camera = camera;
  r.flown_label = "the captures in the order taken (no flight record)";
  std::map<std::string, std::size_t> uses;
  std::vector<std::string> order;
  for (const cat::CatalogEntry& e : *rows) {
    r.captures.push_back(e);
    r.capture_ok.push_back(catalog.check(e).ok);
    r.flown.push_back(e.record.position.head<2>());
    std::string_view s = e.record.sources.view();
    while (!s.empty()) {
      const auto comma = s.find(',');
      const std::string name(s.substr(0, comma));
      if (uses.find(name) == uses.end()) order.push_back(name);
      ++uses[name];
      s = comma == std::string_view::npos ? std::string_view{} : s.substr(comma + 1);
    }
  }
  std::size_t missions = 0;
  std::map<std::string, int> seen;
  for (const auto& e : r.captures) missions += seen[std::string(e.record.mission.view())]++ == 0 ? 1 : 0;
  r.subtitle = std::to_string(r.captures.size()) + " image(s) of " + std::to_string(missions) + " mission(s)";
  for (const std::string& name : order) {
    SourceHealth h;
    h.name = name;
    h.note = "in use at " + std::to_string(uses[name]) + " of " + std::to_string(r.captures.size()) + " captures";
    r.sources.push_back(h);
  }
  return r;
}

}  // namespace firmware::tools
