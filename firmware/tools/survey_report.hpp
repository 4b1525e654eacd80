#pragma once
// The surveyor's report (issue 14): one static HTML file per flight, opened
// from the disk with no server and no script: the hold from above (SVG) with
// the planned and the flown path, each image's footprint and a marker that
// opens the image, a table of the captures (pose, sigma, sources, exposure),
// and the fusion sources' health over the flight. The images are written
// beside it as PNG (payload/catalog/png.hpp: the catalog keeps PGM), under
// `image_dir`, and linked relatively, so the folder can be copied as a whole.
//
// `fly` writes one into each report folder (report.html, report_images/);
// `mav-catalog DIR report` writes one for a catalog alone (no flight: the
// path is the captures' positions in order, the health the sources each
// capture was tagged with).
//
// The footprints are hold_footprint.hpp's, in the hold's box (the floor
// rectangle, 0 to `ceiling`): on the plan each image's part of the floor,
// and a bar along each wall it shows; below the plan an elevation of each
// wall some image shows, seen from inside the hold, with each image's
// polygon on it, linked to the image.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hal/kit/result.hpp"
#include "payload/catalog/floor_footprint.hpp"
#include "payload/catalog/hold_footprint.hpp"
#include "payload/catalog/image_catalog.hpp"

namespace firmware::tools {

// One fusion source over the flight.
struct SourceHealth {
  std::string name;
  double in_use_s = 0, out_s = 0;     // time in use / not in use (of the enabled time)
  bool enabled = true;
  std::uint32_t dropouts = 0;         // in use, then out
  std::vector<std::pair<double, double>> in_use;  // spans [s] where it was in use
  std::string out_reasons;            // the reasons it was out, comma separated
  std::string note;                   // instead of the timeline (a catalog alone: "in N of M captures")
};

struct SurveyReport {
  std::string title;
  std::string subtitle;
  Eigen::Vector2d hold_min = Eigen::Vector2d(0, 0), hold_max = Eigen::Vector2d(20, 15);  // the hold's floor [m]
  double ceiling = 12.0;  // the hold's height above the floor [m]: the walls' top
  std::vector<Eigen::Vector2d> planned;  // the mission's path (start, waypoints)
  std::vector<Eigen::Vector2d> flown;    // where the vehicle went (the truth in simulation)
  std::string flown_label = "flown";
  std::vector<payload::catalog::CatalogEntry> captures;
  std::vector<bool> capture_ok;  // each capture's file checked against its row (empty: not checked)
  std::optional<payload::catalog::DownCamera> camera;  // the footprints (none: markers only)
  double duration_s = 0;  // the health timeline's length [s]
  std::vector<SourceHealth> sources;
  std::string image_dir = "report_images";  // relative to the report
};

// The hold's box of a report: its floor rectangle, from 0 up to its ceiling.
payload::catalog::HoldBox hold_box(const SurveyReport& report);

std::string survey_report_html(const SurveyReport& report);

// Writes `html_path` and each capture's PNG (from the catalog folder's PGM)
// under image_dir beside it. Empty, or the first file that failed and why.
hal::kit::Status write_survey_report(const std::string& html_path, const std::string& catalog_dir,
                                     const SurveyReport& report);

// The captures' rows and checks, and their sources' counts, for a catalog alone.
hal::kit::Result<SurveyReport> survey_from_catalog(const payload::catalog::ImageCatalog& catalog,
                                                   const payload::catalog::DownCamera& camera);

}  // namespace firmware::tools
