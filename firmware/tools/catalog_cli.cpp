#include "firmware/tools/catalog_cli.hpp"

#include <cmath>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/failsafe/failsafe.hpp"
#include "firmware/tools/revisit.hpp"
#include "firmware/tools/survey_report.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/kit/angles.hpp"
#include "hal/kit/command_line.hpp"
#include "hal/kit/number_text.hpp"
#include "payload/catalog/image_catalog.hpp"

namespace firmware::tools {
namespace {

using payload::catalog::CatalogEntry;

constexpr const char* kCommands =
    "commands:\n"
    "  list [MISSION]     every image, or a mission's, in the order taken\n"
    "  near X Y Z R       images taken within R m of (X, Y, Z) [m, hold frame], nearest first\n"
    "  covers X Y         images whose floor footprint holds the floor point (X, Y, 0)\n"
    "  covers SURFACE A B images that hold a point of the hold's floor, a wall or its ceiling: SURFACE is\n"
    "                     floor or ceiling (A B = x y), south or north (the walls at x = min and max; A B =\n"
    "                     y z: where along the wall, at what height), east or west (the walls at y = min and\n"
    "                     max; A B = x z); W's x points north, y west [m]. The hold is --hold's box\n"
    "  verify             re-read every image: size and CRC-32 against its row\n"
    "  revisit ID --out MISSION.json [--standoff H]\n"
    "                     a mission back to image ID's pose (or with the camera H m above the floor,\n"
    "                     the same floor point at the picture's centre), a capture there, validated\n"
    "                     as the flight image validates any\n"
    "  report [--out FILE.html]\n"
    "                     the surveyor's report: the hold from above with each image's footprint and a\n"
    "                     marker that opens it, the captures' table, the sources they were tagged with;\n"
    "                     static HTML, no server (default DIR/report.html, PNGs in report_images/ beside it)\n"
    "Exit status: 0, 1 the catalog cannot be read (or verify found a bad image, or revisit no such\n"
    "image), 2 bad arguments, 70 an internal error.";

void print_header(std::FILE* out, bool distance) {
  std::fprintf(out, "%6s %12s %-16s %4s %8s %8s %8s %7s %7s %8s %6s %6s %6s %5s %-21s %s%s\n", "id", "t[s]", "mission",
               "item", "x", "y", "z", "roll", "pitch", "yaw[deg]", "sx", "sy", "sz", "valid", "file", "sources",
               distance ? "  distance" : "");
}

void print_row(std::FILE* out, const CatalogEntry& e, bool distance) {
  const auto& r = e.record;
  const std::string mission(r.mission.view()), sources(r.sources.view());
  std::fprintf(out, "%6lld %12.3f %-16s %4d %8.3f %8.3f %8.3f %7.2f %7.2f %8.2f %6.3f %6.3f %6.3f %5s %-21s %s",
               static_cast<long long>(e.id), static_cast<double>(r.t) * 1e-9, mission.c_str(), r.item,
               r.position.x(), r.position.y(), r.position.z(), hal::kit::rad_to_deg(r.roll),
               hal::kit::rad_to_deg(r.pitch), hal::kit::rad_to_deg(r.yaw), std::sqrt(std::max(0.0, r.covariance(0, 0))),
               std::sqrt(std::max(0.0, r.covariance(1, 1))), std::sqrt(std::max(0.0, r.covariance(2, 2))),
               r.position_valid ? "yes" : "no", e.file.c_str(), sources.c_str());
  if (distance) std::fprintf(out, "  %.3f", e.distance);
  std::fprintf(out, "\n");
}

int revisit(const std::vector<CatalogEntry>& rows, std::int64_t id, const payload::catalog::DownCamera& camera,
            const std::optional<double>& standoff, const std::string& out_file, std::FILE* out, std::FILE* err) {
  const CatalogEntry* image = nullptr;
  for (const CatalogEntry& e : rows) {
    if (e.id == id) image = &e;
  }
  if (image == nullptr) {
    std::fprintf(err, "mav-catalog: revisit: no image %lld in the catalog\n", static_cast<long long>(id));
    return 1;
  }
  RevisitOptions o;
  o.standoff = standoff;
  const auto m = revisit_mission(*image, camera, o);
  if (!m) {
    std::fprintf(err, "mav-catalog: revisit %lld: %s\n", static_cast<long long>(id), m.error().c_str());
    return 1;
  }
  const std::string mission(image->record.mission.view());
  char description[256];
  char close_up[64] = "";
  if (standoff) std::snprintf(close_up, sizeof close_up, ", close-up: the camera %.2f m above the floor", *standoff);
  std::snprintf(description, sizeof description, "revisit of image %lld (mission %s, item %d)%s",
                static_cast<long long>(id), mission.c_str(), image->record.item, close_up);
  const std::string text = mission_json(*m, description);
  // What inspection-mav reads back is what was validated.
  const hal::kit::Result<control::Mission> back = control::parse_mission(text);
  if (!back) {
    std::fprintf(err, "mav-catalog: revisit: the written mission does not parse: %s\n", back.error().c_str());
    return 1;
  }
  std::ofstream f(out_file, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) {
    std::fprintf(err, "mav-catalog: revisit: cannot write %s\n", out_file.c_str());
    return 1;
  }
  const control::Waypoint& w = m->waypoints.front();
  std::fprintf(out, "revisit of image %lld: waypoint (%.3f, %.3f, %.3f) yaw %.2f deg, capture; wrote %s\n",
               static_cast<long long>(id), w.x, w.y, w.z, hal::kit::rad_to_deg(w.yaw), out_file.c_str());
  return 0;
}

}  // namespace

int run_catalog_cli(int argc, const char* const* argv, std::FILE* out, std::FILE* err) {
  std::string dir, command_text, vehicle_file, out_file;
  std::vector<std::string> rest_args;
  std::optional<double> standoff;
  std::vector<double> hold_box;  // empty: not given
  hal::kit::CommandLine cl("mav-catalog",
                           "Lists and queries an image catalog (payload/catalog), read-only: a running writer is not\n"
                           "disturbed.");
  cl.positional("DIR", dir, "the catalog folder")
      .positional("COMMAND", "list, near, covers, verify, revisit or report (below)",
                  [&command_text](std::string_view v) -> std::string {
                    for (const char* c : {"list", "near", "covers", "verify", "revisit", "report"}) {
                      if (v == c) {
                        command_text = v;
                        return {};
                      }
                    }
                    return "unknown command (list, near, covers, verify, revisit, report)";
                  })
      .rest("ARG", rest_args, "the command's arguments")
      .text("--vehicle", vehicle_file, "FILE",
            "vehicle description of the downward camera (covers, revisit, report; default: built in)")
      .output_file("--out", out_file, "FILE", "revisit: the mission written; report: the HTML page")
      .number("--standoff", standoff, hal::kit::Bounds::above(0), "H",
              "revisit: the camera H m above the floor, the picture's centre kept")
      .numbers("--hold", hold_box, 5, 5, hal::kit::Bounds{}, "X0,Y0,X1,Y1,CEILING",
               "covers SURFACE, report: the hold's inside, floor at z = 0 [m] (default: the flight image's geofence)")
      .epilog(kCommands);
  if (const auto rc = cl.parse(argc, argv, out, err)) return *rc;
  const std::string_view command = command_text;
  const std::vector<std::string_view> rest(rest_args.begin(), rest_args.end());
  // The numbers, before anything is opened: a typo is an argument error whatever the folder holds.
  std::vector<double> numbers;
  std::size_t want = 0;
  if (command == "near") want = 4;
  else if (command == "covers") want = rest.size() == 3 ? 3 : 2;
  else if (command == "revisit") want = 1;
  else if (command == "report") want = 0;
  else if (command == "list" || command == "verify") want = 0;
  else return cl.fail("COMMAND", "unknown command", command, err);  // the declaration refuses it first
  if (command == "list" && rest.size() > 1) return cl.fail("list", "takes at most one mission name", rest[1], err);
  if (command != "list" && rest.size() != want) {
    char why[96];
    std::snprintf(why, sizeof why, "takes %zu argument(s) (%s), got %zu", want,
                  command == "near"      ? "X Y Z R"
                  : command == "covers"  ? "X Y, or SURFACE A B"
                  : command == "revisit" ? "ID"
                                         : "none",
                  rest.size());
    return cl.fail(command, why, std::nullopt, err);
  }
  if (command == "revisit" && out_file.empty()) return cl.fail("--out", "revisit needs --out MISSION.json", std::nullopt, err);
  if (command != "revisit" && standoff) return cl.fail("--standoff", "belongs to revisit", std::nullopt, err);
  if (command != "revisit" && command != "report" && !out_file.empty()) {
    return cl.fail("--out", "belongs to revisit and report", std::nullopt, err);
  }
  std::int64_t revisit_id = 0;
  if (command == "revisit") {
    const auto v = hal::kit::parse_count(rest[0]);
    if (!v || *v < 1 || *v > 9'000'000'000'000'000ull) return cl.fail("revisit", "needs an image id >= 1", rest[0], err);
    revisit_id = static_cast<std::int64_t>(*v);
  }
  // The hold the footprints land in: the flight image's geofence box unless given.
  const control::Geofence fence;
  payload::catalog::HoldBox hold;
  hold.min = fence.min;
  hold.max = fence.max;
  if (!hold_box.empty()) {
    if (!((command == "covers" && rest.size() == 3) || command == "report")) {
      return cl.fail("--hold", "belongs to covers SURFACE A B and report", std::nullopt, err);
    }
    hold.min = Eigen::Vector3d(hold_box[0], hold_box[1], 0.0);
    hold.max = Eigen::Vector3d(hold_box[2], hold_box[3], hold_box[4]);
  }
  if (!payload::catalog::is_valid(hold)) {
    return cl.fail("--hold", "needs X0 < X1, Y0 < Y1 and a ceiling above 0", std::nullopt, err);
  }
  std::optional<payload::catalog::Surface> surface;
  if (command == "covers" && rest.size() == 3) {
    surface = payload::catalog::surface_from_name(rest[0]);
    if (!surface) return cl.fail("covers", "needs a surface: floor, south, north, east, west or ceiling", rest[0], err);
  }
  if (command == "near" || command == "covers") {
    for (const std::string_view t : std::span<const std::string_view>(rest).subspan(surface ? 1 : 0)) {
      const auto v = hal::kit::parse_double(t);
      if (!v) return cl.fail(command, "needs numbers", t, err);
      numbers.push_back(*v);
    }
    if (command == "near" && numbers[3] < 0.0) return cl.fail("near", "needs a radius R >= 0", rest[3], err);
  }
  if (surface && !payload::catalog::on_surface(hold, *surface, Eigen::Vector2d(numbers[0], numbers[1]))) {
    const auto [lo, hi] = payload::catalog::surface_extent(hold, *surface);
    char why[160];
    std::snprintf(why, sizeof why, "the point is not on the %s%s: %s must be within [%g, %g] and %s within [%g, %g]",
                  payload::catalog::surface_name(*surface), payload::catalog::is_wall(*surface) ? " wall" : "",
                  payload::catalog::first_axis(*surface), lo.x(), hi.x(), payload::catalog::second_axis(*surface),
                  lo.y(), hi.y());
    return cl.fail("covers", why, std::nullopt, err);
  }
  std::optional<payload::catalog::DownCamera> camera;
  if (command == "covers" || command == "revisit" || command == "report") {
    payload::catalog::DownCamera c;
    if (vehicle_file.empty()) {
      const auto& cal = builtin_vehicle().camera.calibration;
      c.model = cal;
      c.T_BS = cal.T_BS;
    } else {
      const auto v = read_vehicle_description(vehicle_file);
      if (!v) return cl.fail("--vehicle", v.error().view(), std::nullopt, err);
      c.model = v->camera.calibration;
      c.T_BS = v->camera.calibration.T_BS;
    }
    camera = c;
  }

  auto cat = payload::catalog::ImageCatalog::open(dir, payload::catalog::OpenMode::read_only);
  if (!cat) {
    std::fprintf(err, "mav-catalog: %s\n", cat.error().c_str());
    return 1;
  }
  const auto& rep = (*cat)->open_report();
  if (rep.temp_files + rep.orphan_images > 0) {
    std::fprintf(err, "mav-catalog: %u unfinished store(s) left in images/ (the next writer removes them)\n",
                 rep.temp_files + rep.orphan_images);
  }
  if (rep.rows_without_image > 0) {
    std::fprintf(err, "mav-catalog: %u row(s) have no image file\n", rep.rows_without_image);
  }

  if (command == "report") {
    auto report = survey_from_catalog(**cat, *camera);
    if (!report) {
      std::fprintf(err, "mav-catalog: %s\n", report.error().c_str());
      return 1;
    }
    report->hold_min = hold.min.head<2>();
    report->hold_max = hold.max.head<2>();
    report->ceiling = hold.max.z();
    const std::string html = out_file.empty() ? dir + "/report.html" : out_file;
    if (const hal::kit::Status s = write_survey_report(html, dir, *report); !s) {
      std::fprintf(err, "mav-catalog: report: %s\n", s.error().c_str());
      return 1;
    }
    std::fprintf(out, "wrote %s (%zu image(s))\n", html.c_str(), report->captures.size());
    return 0;
  }
  hal::kit::Result<std::vector<CatalogEntry>> rows = std::vector<CatalogEntry>{};
  if (command == "list") {
    rows = (*cat)->list(rest.empty() ? std::string_view{} : rest[0]);
  } else if (command == "near") {
    rows = (*cat)->near(Eigen::Vector3d(numbers[0], numbers[1], numbers[2]), numbers[3]);
  } else if (command == "covers" && surface) {
    const Eigen::Vector2d at(numbers[0], numbers[1]);
    const Eigen::Vector3d p = payload::catalog::surface_point(hold, *surface, at);
    std::fprintf(out, "the %s%s at %s %.3f m, %s %.3f m: (%.3f, %.3f, %.3f) in the hold\n",
                 payload::catalog::surface_name(*surface), payload::catalog::is_wall(*surface) ? " wall" : "",
                 payload::catalog::first_axis(*surface), at.x(), payload::catalog::second_axis(*surface), at.y(), p.x(),
                 p.y(), p.z());
    rows = (*cat)->covering(*surface, at, *camera, hold);
  } else if (command == "covers") {
    rows = (*cat)->covering(Eigen::Vector2d(numbers[0], numbers[1]), *camera);
  } else {
    rows = (*cat)->list();
  }
  if (!rows) {
    std::fprintf(err, "mav-catalog: %s\n", rows.error().c_str());
    return 1;
  }
  if (command == "revisit") return revisit(*rows, revisit_id, *camera, standoff, out_file, out, err);
  if (command == "verify") {
    std::size_t bad = 0;
    for (const CatalogEntry& e : *rows) {
      const auto c = (*cat)->check(e);
      if (!c.ok) {
        ++bad;
        std::fprintf(out, "bad %lld: %s\n", static_cast<long long>(e.id), c.problem.c_str());
      }
    }
    std::fprintf(out, "%zu image(s) checked, %zu bad\n", rows->size(), bad);
    return bad == 0 && rep.rows_without_image == 0 ? 0 : 1;
  }
  const bool distance = command == "near";
  print_header(out, distance);
  for (const CatalogEntry& e : *rows) print_row(out, e, distance);
  std::fprintf(out, "%zu image(s)\n", rows->size());
  return 0;
}

}  // namespace firmware::tools
