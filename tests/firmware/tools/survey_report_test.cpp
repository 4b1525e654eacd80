// The surveyor's report's map: each image's footprint is drawn on the hold's
// floor only, never past its walls.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>

#include "firmware/tools/survey_report.hpp"
#include "firmware/vehicle_description.hpp"

namespace {

// The numbers of an SVG attribute list "x1,y1 x2,y2 ...".
std::vector<std::pair<double, double>> points_of(const std::string& text) {
  std::vector<std::pair<double, double>> out;
  std::istringstream in(text);
  std::string pair;
  while (in >> pair) {
    const auto comma = pair.find(',');
    out.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return out;
}

// The value of attribute `name` in the tag that starts at `from` (std::regex is
// left out: GCC 12's -Wmaybe-uninitialized fires inside it in the ASan build).
std::string attribute(const std::string& html, std::size_t from, const std::string& name) {
  const std::size_t at = html.find(" " + name + "=\"", from);
  REQUIRE(at != std::string::npos);
  const std::size_t begin = at + name.size() + 3;
  return html.substr(begin, html.find('"', begin) - begin);
}

}  // namespace

TEST_CASE("the report draws a footprint only on the hold's floor, clipped at its walls") {
  firmware::tools::SurveyReport r;
  r.title = "clip";
  payload::catalog::DownCamera cam;
  const auto& cal = firmware::builtin_vehicle().camera.calibration;
  cam.model = cal;
  cam.T_BS = cal.T_BS;
  r.camera = cam;
  payload::catalog::CatalogEntry high_in_corner;  // 4 m up, 0.5 m from two walls: its view runs past both
  high_in_corner.id = 1;
  high_in_corner.record.position = Eigen::Vector3d(19.5, 0.5, 4.0);
  payload::catalog::CatalogEntry middle;  // well inside: drawn whole
  middle.id = 2;
  middle.record.position = Eigen::Vector3d(10.0, 7.5, 1.5);
  r.captures = {high_in_corner, middle};
  const std::string html = firmware::tools::survey_report_html(r);

  const std::size_t rect = html.find("<rect class=\"hold\"");
  REQUIRE(rect != std::string::npos);
  const double x0 = std::stod(attribute(html, rect, "x")), y0 = std::stod(attribute(html, rect, "y"));
  const double x1 = x0 + std::stod(attribute(html, rect, "width")), y1 = y0 + std::stod(attribute(html, rect, "height"));
  int polygons = 0;
  for (std::size_t at = html.find("<polygon class=\"footprint\""); at != std::string::npos;
       at = html.find("<polygon class=\"footprint\"", at + 1)) {
    ++polygons;
    for (const auto& [x, y] : points_of(attribute(html, at, "points"))) {
      CHECK(x >= x0 - 0.11);  // the SVG's one decimal
      CHECK(x <= x1 + 0.11);
      CHECK(y >= y0 - 0.11);
      CHECK(y <= y1 + 0.11);
    }
  }
  CHECK(polygons == 2);
}
