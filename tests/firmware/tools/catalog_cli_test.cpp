// mav-catalog against a catalog made here: what each command prints and
// returns, and its refusals.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "control/mission/mission.hpp"
#include "firmware/tools/catalog_cli.hpp"
#include "firmware/vehicle_description.hpp"
#include "payload/catalog/floor_footprint.hpp"
#include "payload/catalog/hold_footprint.hpp"
#include "payload/catalog/image_catalog.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"

using namespace payload::catalog;

namespace {

struct Run {
  int status = 0;
  std::string out, err;
};

std::string slurp(std::FILE* f) {
  std::string s;
  std::rewind(f);
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}

Run run(const std::vector<std::string>& args) {
  std::vector<const char*> argv{"mav-catalog"};
  for (const auto& a : args) argv.push_back(a.c_str());
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  Run r;
  r.status = firmware::tools::run_catalog_cli(static_cast<int>(argv.size()), argv.data(), out, err);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::string read_text(const std::filesystem::path& p) {
  std::string s(std::filesystem::file_size(p), '\0');
  std::ifstream in(p, std::ios::binary);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

std::size_t lines_with(const std::string& text, const std::string& what) {
  std::size_t n = 0, at = 0;
  while ((at = text.find(what, at)) != std::string::npos) {
    ++n;
    at += what.size();
  }
  return n;
}

// Three captures, 2 m up and level at yaw 0: ids 1 and 2 of "hold_survey", 3 of "bulkhead".
void make_catalog(const std::string& dir) {
  auto cat = ImageCatalog::open(dir, OpenMode::write);
  REQUIRE(cat.ok());
  const auto px = catalog_test::make_pixels(32, 24, 1);
  const double xs[] = {2.0, 2.5, 9.0};
  for (int i = 0; i < 3; ++i) {
    CaptureRecord r = catalog_test::make_record(i, i < 2 ? "hold_survey" : "bulkhead");
    r.position = Eigen::Vector3d(xs[i], 3.0, 2.0);
    r.roll = r.pitch = r.yaw = 0.0;
    REQUIRE((*cat)->store(r, GreyImageView{px.data(), 32, 24, 32}).ok());
  }
}

}  // namespace

TEST_CASE("mav-catalog list prints every image or a mission's, one line each", "[catalog][cli]") {
  catalog_test::ScratchFolder dir;
  make_catalog(dir.str());
  const Run all = run({dir.str(), "list"});
  CHECK(all.status == 0);
  CHECK(all.out.find("3 image(s)") != std::string::npos);
  CHECK(lines_with(all.out, "images/00000000") == 3);
  const Run one = run({dir.str(), "list", "bulkhead"});
  CHECK(one.status == 0);
  CHECK(one.out.find("images/0000000003.pgm") != std::string::npos);
  CHECK(one.out.find("1 image(s)") != std::string::npos);
}

TEST_CASE("mav-catalog near prints the images within the radius with their distance", "[catalog][cli]") {
  catalog_test::ScratchFolder dir;
  make_catalog(dir.str());
  const Run r = run({dir.str(), "near", "2.1", "3", "2", "1"});
  CHECK(r.status == 0);
  CHECK(r.out.find("2 image(s)") != std::string::npos);
  CHECK(r.out.find("images/0000000003.pgm") == std::string::npos);
  CHECK(r.out.find("0.100") != std::string::npos);  // id 1's distance
}

TEST_CASE("mav-catalog covers uses the vehicle's downward camera", "[catalog][cli]") {
  catalog_test::ScratchFolder dir;
  make_catalog(dir.str());
  // Below id 3 (9, 3): only it; between 1 and 2 (0.5 m apart): both, since
  // the built-in camera (EuRoC cam0's calibration) sees about +-1 m along
  // the body's x from 2 m up; 22 m away: none.
  const auto& cal = firmware::builtin_vehicle().camera.calibration;
  DownCamera cam;
  cam.model = cal;
  cam.T_BS = cal.T_BS;
  CaptureRecord above;
  above.position = Eigen::Vector3d(2.0, 3.0, 2.0);
  REQUIRE(sees_floor_point(cam, body_pose(above), Eigen::Vector2d(2.9, 3.0)));
  REQUIRE_FALSE(sees_floor_point(cam, body_pose(above), Eigen::Vector2d(3.5, 3.0)));
  const Run r3 = run({dir.str(), "covers", "9", "3"});
  CHECK(r3.status == 0);
  CHECK(r3.out.find("1 image(s)") != std::string::npos);
  CHECK(r3.out.find("images/0000000003.pgm") != std::string::npos);
  const Run r12 = run({dir.str(), "covers", "2.25", "3"});
  CHECK(r12.out.find("2 image(s)") != std::string::npos);
  const Run none = run({dir.str(), "covers", "-20", "3"});
  CHECK(none.status == 0);
  CHECK(none.out.find("0 image(s)") != std::string::npos);
}

TEST_CASE("mav-catalog covers SURFACE A B finds the images of a wall's point: where along it, at what height",
          "[catalog][cli][walls]") {
  catalog_test::ScratchFolder dir;
  {
    auto cat = ImageCatalog::open(dir.str(), OpenMode::write);
    REQUIRE(cat.ok());
    const auto px = catalog_test::make_pixels(32, 24, 1);
    CaptureRecord r = catalog_test::make_record(0, "walls");
    r.position = Eigen::Vector3d(1.0, 7.5, 3.0);  // 1 m from the south wall (x = 0), 3 m up, level at yaw 0
    r.roll = r.pitch = r.yaw = 0.0;
    REQUIRE((*cat)->store(r, GreyImageView{px.data(), 32, 24, 32}).ok());
    r.position = Eigen::Vector3d(10.0, 7.5, 3.0);  // the middle: the floor only
    REQUIRE((*cat)->store(r, GreyImageView{px.data(), 32, 24, 32}).ok());
  }
  // What the built-in camera (the vehicle's) shows from there, in the default hold (20 x 15 x 12 m).
  const auto& cal = firmware::builtin_vehicle().camera.calibration;
  DownCamera cam;
  cam.model = cal;
  cam.T_BS = cal.T_BS;
  CaptureRecord at;
  at.position = Eigen::Vector3d(1.0, 7.5, 3.0);
  REQUIRE(sees_surface_point(cam, body_pose(at), HoldBox{}, Surface::south, {7.5, 0.3}));
  REQUIRE_FALSE(sees_surface_point(cam, body_pose(at), HoldBox{}, Surface::south, {7.5, 2.5}));  // too high
  const Run low = run({dir.str(), "covers", "south", "7.5", "0.3"});
  INFO(low.err);
  CHECK(low.status == 0);
  CHECK(low.out.find("the south wall at y 7.500 m, z 0.300 m: (0.000, 7.500, 0.300) in the hold") != std::string::npos);
  CHECK(low.out.find("1 image(s)") != std::string::npos);
  CHECK(low.out.find("images/0000000001.pgm") != std::string::npos);
  const Run high = run({dir.str(), "covers", "south", "7.5", "2.5"});
  CHECK(high.status == 0);
  CHECK(high.out.find("0 image(s)") != std::string::npos);
  // The floor by name: the same as covers X Y inside the hold.
  const Run floor = run({dir.str(), "covers", "floor", "10", "7.5"});
  CHECK(floor.out.find("images/0000000002.pgm") != std::string::npos);
  CHECK(floor.out.find("1 image(s)") != std::string::npos);
  // Another hold: its south wall 1.5 m further back is out of the picture.
  const Run moved = run({dir.str(), "covers", "south", "7.5", "0.3", "--hold", "-1.5,0,20,15,12"});
  CHECK(moved.status == 0);
  CHECK(moved.out.find("(-1.500, 7.500, 0.300) in the hold") != std::string::npos);
  CHECK(moved.out.find("0 image(s)") != std::string::npos);
  // Off the wall: refused, saying where the wall is.
  const Run off = run({dir.str(), "covers", "south", "16", "1"});
  CHECK(off.status == 2);
  CHECK(off.err.find("y must be within [0, 15]") != std::string::npos);
  // The report shows the south wall's elevation with the image on it.
  REQUIRE(run({dir.str(), "report"}).status == 0);
  const std::string html = read_text(dir.path() / "report.html");
  CHECK(lines_with(html, "<svg id=\"wall-south\"") == 1);
  CHECK(lines_with(html, "<a class=\"wall-marker\" href=\"report_images/1.png\">") == 1);
  CHECK(lines_with(html, "<a class=\"wall-marker\"") == 1);
}

TEST_CASE("mav-catalog revisit writes a validated mission back to the image's pose, or to a stand-off", "[catalog][cli]") {
  catalog_test::ScratchFolder dir;
  make_catalog(dir.str());
  const std::string file = (dir.path() / "revisit.json").string();
  const Run r = run({dir.str(), "revisit", "2", "--out", file});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("revisit of image 2") != std::string::npos);
  hal::kit::Result<control::Mission> m = control::load_mission_file(file);
  REQUIRE(m.ok());
  REQUIRE(m.value().waypoints.size() == 1);
  const control::Waypoint& w = m.value().waypoints[0];
  CHECK(w.x == Approx(2.5));  // image 2's pose
  CHECK(w.y == Approx(3.0));
  CHECK(w.z == Approx(2.0));
  CHECK(w.capture);
  CHECK(m.value().land);

  // A close-up: the camera 1 m above the floor, the same floor point at the picture's centre.
  const Run c = run({dir.str(), "revisit", "2", "--standoff", "1", "--out", file});
  REQUIRE(c.status == 0);
  m = control::load_mission_file(file);
  REQUIRE(m.ok());
  const control::Waypoint& v = m.value().waypoints[0];
  const auto& cal = firmware::builtin_vehicle().camera.calibration;
  DownCamera cam;
  cam.model = cal;
  cam.T_BS = cal.T_BS;
  CaptureRecord old_pose, new_pose;
  old_pose.position = Eigen::Vector3d(2.5, 3.0, 2.0);
  new_pose.position = Eigen::Vector3d(v.x, v.y, v.z);
  new_pose.yaw = v.yaw;
  Eigen::Vector2d old_centre, new_centre;
  REQUIRE(centre_floor_point(cam, body_pose(old_pose), old_centre));
  REQUIRE(centre_floor_point(cam, body_pose(new_pose), new_centre));
  CHECK((old_centre - new_centre).norm() < 1e-9);
  CHECK((body_pose(new_pose) * cam.T_BS).translation().z() == Approx(1.0));  // the camera's stand-off

  // Refusals: no such image; a stand-off the mission's minimum height refuses (named).
  CHECK(run({dir.str(), "revisit", "7", "--out", file}).status == 1);
  const Run low = run({dir.str(), "revisit", "2", "--standoff", "0.2", "--out", file});
  CHECK(low.status == 1);
  CHECK(low.err.find("takeoff_height") != std::string::npos);
}

TEST_CASE("mav-catalog report writes the static report with a marker, a row and a PNG per image", "[catalog][cli]") {
  catalog_test::ScratchFolder dir;
  make_catalog(dir.str());
  const Run r = run({dir.str(), "report"});
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.out.find("(3 image(s))") != std::string::npos);
  const std::string html = read_text(dir.path() / "report.html");
  CHECK(lines_with(html, "<a class=\"marker\"") == 3);
  CHECK(lines_with(html, "<tr id=\"image-") == 3);
  CHECK(lines_with(html, "checksum ok") == 3);
  CHECK(html.find("in use at 3 of 3 captures") != std::string::npos);  // "laser,mirror_height,tracker" on each
  for (int id : {1, 2, 3}) {
    const std::string png = read_text(dir.path() / ("report_images/" + std::to_string(id) + ".png"));
    INFO(id);
    REQUIRE(png.size() > 33);
    CHECK(png.compare(1, 3, "PNG") == 0);
    CHECK(static_cast<unsigned char>(png[19]) == 32);  // IHDR width 32
    CHECK(static_cast<unsigned char>(png[23]) == 24);  // height 24
    CHECK(html.find("href=\"report_images/" + std::to_string(id) + ".png\"") != std::string::npos);
  }
  // Elsewhere with --out; a damaged image is marked.
  {
    std::fstream f(dir.path() / "images/0000000002.pgm", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(20);
    f.put('\x7f');
  }
  const std::string other = (dir.path() / "elsewhere" ).string();
  std::filesystem::create_directories(other);
  REQUIRE(run({dir.str(), "report", "--out", other + "/survey.html"}).status == 0);
  const std::string html2 = read_text(other + "/survey.html");
  CHECK(lines_with(html2, "checksum ok") == 2);
  CHECK(lines_with(html2, "BAD") == 1);
  CHECK(std::filesystem::exists(other + "/report_images/3.png"));
}

TEST_CASE("mav-catalog verify finds a damaged image and exits 1", "[catalog][cli]") {
  catalog_test::ScratchFolder dir;
  make_catalog(dir.str());
  CHECK(run({dir.str(), "verify"}).status == 0);
  {
    std::fstream f(dir.path() / "images/0000000002.pgm", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(20);
    f.put('\x7f');
  }
  const Run r = run({dir.str(), "verify"});
  CHECK(r.status == 1);
  CHECK(r.out.find("bad 2") != std::string::npos);
  CHECK(r.out.find("3 image(s) checked, 1 bad") != std::string::npos);
}

TEST_CASE("mav-catalog refuses bad arguments with exit 2 and a folder that is no catalog with exit 1", "[catalog][cli]") {
  catalog_test::ScratchFolder dir;
  make_catalog(dir.str());
  for (const auto& args : std::vector<std::vector<std::string>>{
           {},
           {dir.str()},
           {dir.str(), "bogus"},
           {dir.str(), "near", "1", "2", "3"},
           {dir.str(), "near", "1", "2", "3", "x"},
           {dir.str(), "near", "1", "2", "3", "-1"},
           {dir.str(), "near", "1", "nan", "3", "1"},
           {dir.str(), "covers", "1"},
           {dir.str(), "covers", "1", "2abc"},
           {dir.str(), "list", "a", "b"},
           {dir.str(), "list", "--bogus"},
           {dir.str(), "covers", "1", "2", "--vehicle"},
           {dir.str(), "covers", "1", "2", "--vehicle", "/nonexistent.yaml"},
           {dir.str(), "revisit", "1"},                                  // no --out
           {dir.str(), "revisit", "1.5", "--out", "/tmp/never.json"},   // not an id
           {dir.str(), "revisit", "0", "--out", "/tmp/never.json"},
           {dir.str(), "revisit", "1", "--out", "/tmp/never.json", "--standoff", "-1"},
           {dir.str(), "list", "--out", "/tmp/never.json"},             // revisit's and report's options only
           {dir.str(), "report", "--standoff", "1"},
           {dir.str(), "report", "3"},
           {dir.str(), "covers", "port", "1", "2"},                    // no such surface
           {dir.str(), "covers", "south", "x", "2"},
           {dir.str(), "covers", "south", "16", "1"},                  // off the wall's face
           {dir.str(), "covers", "south", "1", "2", "3"},
           {dir.str(), "covers", "south", "1", "2", "--hold", "5,0,2,15,12"},  // an empty box
           {dir.str(), "covers", "south", "1", "2", "--hold", "0,0,20,15"},
           {dir.str(), "covers", "1", "2", "--hold", "0,0,20,15,12"},      // the floor query has no walls
           {dir.str(), "list", "--hold", "0,0,20,15,12"},
       }) {
    const Run r = run(args);
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK_FALSE(r.err.empty());
  }
  const Run missing = run({"/nonexistent", "list"});
  CHECK(missing.status == 1);
  CHECK(missing.err.find("not an image catalog") != std::string::npos);
}
