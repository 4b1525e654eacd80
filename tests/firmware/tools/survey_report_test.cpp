// The surveyor's report's map: each image's footprint is drawn on the hold's
// floor only, never past its walls; what an image shows of a wall is drawn on
// that wall's elevation.
#include <catch2/catch.hpp>

#include <algorithm>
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

namespace {

// 200 x 100 px, f = 100 px, looking straight down (tests/payload/catalog/hold_footprint_test.cpp): 0.5 m from the
// south wall at 2 m the picture shows the wall's trapezoid (y, z) (5.5, 0) (9.5, 0) (8.5, 1) (6.5, 1).
payload::catalog::DownCamera pinhole_down() {
  payload::catalog::DownCamera c;
  c.model.fu = c.model.fv = 100.0;
  c.model.cu = 99.5;
  c.model.cv = 49.5;
  c.model.width = 200;
  c.model.height = 100;
  Eigen::Matrix3d R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  c.T_BS.linear() = R;
  return c;
}

// The text of the SVG element with id `id`.
std::string svg_with_id(const std::string& html, const std::string& id) {
  const std::size_t at = html.find("<svg id=\"" + id + "\"");
  if (at == std::string::npos) return {};
  return html.substr(at, html.find("</svg>", at) - at);
}

}  // namespace

TEST_CASE("the report draws an image of a wall on the wall's elevation, seen from inside, and a bar on the plan") {
  firmware::tools::SurveyReport r;
  r.title = "walls";
  r.camera = pinhole_down();
  payload::catalog::CatalogEntry wall;  // 0.5 m from the south wall (x = 0), 2 m up
  wall.id = 7;
  wall.record.position = Eigen::Vector3d(0.5, 7.5, 2.0);
  payload::catalog::CatalogEntry middle;  // the floor only
  middle.id = 8;
  middle.record.position = Eigen::Vector3d(10.0, 7.5, 2.0);
  r.captures = {wall, middle};
  const std::string html = firmware::tools::survey_report_html(r);

  // The south wall's elevation: y to the right from 0, z up to the 12 m ceiling, 20 px per metre and a 30 px
  // margin: (y, z) -> (30 + 20 y, 30 + 20 (12 - z)).
  const std::string south = svg_with_id(html, "wall-south");
  REQUIRE_FALSE(south.empty());
  const std::size_t poly = south.find("<polygon class=\"wall-footprint\"");
  REQUIRE(poly != std::string::npos);
  CHECK(south.find("<polygon class=\"wall-footprint\"", poly + 1) == std::string::npos);  // one image shows it
  auto pts = points_of(attribute(south, poly, "points"));
  std::sort(pts.begin(), pts.end());
  REQUIRE(pts.size() == 4);
  CHECK(pts[0] == std::pair<double, double>(140.0, 270.0));  // (5.5, 0)
  CHECK(pts[1] == std::pair<double, double>(160.0, 250.0));  // (6.5, 1)
  CHECK(pts[2] == std::pair<double, double>(200.0, 250.0));  // (8.5, 1)
  CHECK(pts[3] == std::pair<double, double>(220.0, 270.0));  // (9.5, 0)
  // It links the image, and says what it shows.
  CHECK(south.find("<a class=\"wall-marker\" href=\"report_images/7.png\">") != std::string::npos);
  CHECK(south.find("image 7 on the south wall: 3.00 m^2 around y 7.50 m") != std::string::npos);
  // No other wall is seen; the page says so.
  CHECK(svg_with_id(html, "wall-north").empty());
  CHECK(svg_with_id(html, "wall-east").empty());
  CHECK(svg_with_id(html, "wall-west").empty());
  CHECK(html.find("No image shows the west, north, east walls.") != std::string::npos);
  // On the plan (40 px per metre, y up): a bar along x = 0 from y 5.5 to 9.5, linked to the wall's elevation.
  const std::string plan = svg_with_id(html, "hold");
  const std::size_t bar = plan.find("<a class=\"wall-seen\" href=\"#wall-south\">");
  REQUIRE(bar != std::string::npos);
  CHECK(std::stod(attribute(plan, bar, "x1")) == Approx(30.0));
  CHECK(std::stod(attribute(plan, bar, "x2")) == Approx(30.0));
  CHECK(std::stod(attribute(plan, bar, "y1")) == Approx(30.0 + (15 - 5.5) * 40));
  CHECK(std::stod(attribute(plan, bar, "y2")) == Approx(30.0 + (15 - 9.5) * 40));
  CHECK(plan.find("<a class=\"wall-seen\"", bar + 1) == std::string::npos);
  // Both images' floor parts are on the plan: the wall image's stops at the wall.
  CHECK(plan.find("<polygon class=\"footprint\"") != std::string::npos);
}

TEST_CASE("the report's walls are each seen from inside: the north wall's y runs right to left") {
  firmware::tools::SurveyReport r;
  r.title = "north";
  r.camera = pinhole_down();
  r.ceiling = 6.0;
  payload::catalog::CatalogEntry e;  // 0.5 m from the north wall (x = 20): the same trapezoid there
  e.id = 1;
  e.record.position = Eigen::Vector3d(19.5, 7.5, 2.0);
  r.captures = {e};
  const std::string html = firmware::tools::survey_report_html(r);
  const std::string north = svg_with_id(html, "wall-north");
  REQUIRE_FALSE(north.empty());
  // 15 m wide, 6 m high: (y, z) -> (30 + 20 (15 - y), 30 + 20 (6 - z)).
  CHECK(std::stod(attribute(north, 0, "width")) == Approx(60 + 15 * 20));
  CHECK(std::stod(attribute(north, 0, "height")) == Approx(60 + 6 * 20));
  auto pts = points_of(attribute(north, north.find("<polygon class=\"wall-footprint\""), "points"));
  std::sort(pts.begin(), pts.end());
  REQUIRE(pts.size() == 4);
  CHECK(pts[0] == std::pair<double, double>(140.0, 150.0));  // (9.5, 0)
  CHECK(pts[1] == std::pair<double, double>(160.0, 130.0));  // (8.5, 1)
  CHECK(pts[2] == std::pair<double, double>(200.0, 130.0));  // (6.5, 1)
  CHECK(pts[3] == std::pair<double, double>(220.0, 150.0));  // (5.5, 0)
  CHECK(html.find("The north wall (x = 20), seen from inside: y from 15 on the left to 0 on the right") != std::string::npos);
}
