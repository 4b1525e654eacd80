// The surveyor's report's map: each image's footprint is drawn on the hold's
// floor only, never past its walls.
#include <catch2/catch.hpp>

#include <regex>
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

  const std::regex rect(R"re(<rect class="hold" x="([-0-9.]+)" y="([-0-9.]+)" width="([-0-9.]+)" height="([-0-9.]+)")re");
  std::smatch m;
  REQUIRE(std::regex_search(html, m, rect));
  const double x0 = std::stod(m[1]), y0 = std::stod(m[2]), x1 = x0 + std::stod(m[3]), y1 = y0 + std::stod(m[4]);
  const std::regex poly(R"re(<polygon class="footprint" points="([^"]*)")re");
  int polygons = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), poly); it != std::sregex_iterator(); ++it) {
    ++polygons;
    for (const auto& [x, y] : points_of((*it)[1])) {
      CHECK(x >= x0 - 0.11);  // the SVG's one decimal
      CHECK(x <= x1 + 0.11);
      CHECK(y >= y0 - 0.11);
      CHECK(y <= y1 + 0.11);
    }
  }
  CHECK(polygons == 2);
}
