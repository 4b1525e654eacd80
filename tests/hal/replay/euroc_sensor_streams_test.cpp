// The optional streams of the EuRoC-style folder: scan0 (laser scans and the
// scanner's sensor.yaml with its mirror sectors), tracker0 (optical-tracker
// fixes with their arrival time) and baro0 (pressure height).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "hal/replay/euroc.hpp"
#include "scratch_dir.hpp"

using namespace hal::replay;
using test_support::ScratchDir;

namespace {

LaserCalibration urg_like() {
  LaserCalibration c;
  c.present = true;
  c.T_BL.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()).toRotationMatrix();
  c.T_BL.translation() = Eigen::Vector3d(0.0, 0.0, 0.08);
  c.rate_hz = 10.0;
  c.beams = 11;
  c.angle_min = -2.356194490192345;
  c.angle_increment = 0.006135923151542565;
  c.min_range = 0.02;
  c.max_range = 5.6;
  c.mirror_count = 2;
  c.mirror[0] = {0, 2, Eigen::Vector3d(-0.02, -0.046, 0.08), Eigen::Vector3d(0.1, 0.0, -1.0).normalized(), 0.05};
  c.mirror[1] = {8, 10, Eigen::Vector3d(-0.02, 0.046, 0.08), Eigen::Vector3d(0.0, 0.0, -1.0), 0.05};
  return c;
}

// A folder with the mandatory streams (one frame, a few samples) plus scan0,
// tracker0 and baro0.
Dataset with_sensor_streams() {
  Dataset d;
  d.camera.width = 752;
  d.camera.height = 480;
  d.camera.rate_hz = 20.0;
  d.camera.fu = d.camera.fv = 450.0;
  d.camera.cu = 376.0;
  d.camera.cv = 240.0;
  d.frames.push_back({1'000'000'000, ""});
  for (int k = 0; k < 5; ++k) {
    d.attitude.push_back({1'000'000'000 + k * 5'000'000LL, 0.0, 0.0, 0.1});
    d.height.push_back({1'000'000'000 + k * 5'000'000LL, 1.0});
  }
  d.laser = urg_like();
  for (int k = 0; k < 4; ++k) {
    ScanRecord s;
    s.t = 1'000'000'000 + k * 100'000'000LL;
    for (int i = 0; i < 11; ++i) s.ranges.push_back(static_cast<float>(1.0 + 0.1234 * i + 0.01 * k));
    s.ranges[5] = std::numeric_limits<float>::quiet_NaN();
    s.ranges[6] = 0.0f;  // also "no return"
    d.scans.push_back(s);
  }
  for (int k = 0; k < 3; ++k) {
    const hal::TimeNs t = 1'000'000'000 + k * 100'000'000LL;
    d.tracker.push_back({t, t + 70'000'000 + k * 1'000'000, {1.25 + k, -2.5, 1.125}, 0.005});
  }
  for (int k = 0; k < 6; ++k) d.baro.push_back({1'000'000'000 + k * 20'000'000LL, 12.5 + 0.01 * k});
  return d;
}

std::string write(const ScratchDir& dir, const Dataset& d) {
  auto w = write_euroc(dir.path().string(), d, [](std::size_t, const std::string& path) {
    std::ofstream(path) << "png";
    return true;
  });
  REQUIRE(w.ok());
  return dir.path().string();
}

void replace_line(const std::filesystem::path& file, int line, const std::string& text) {
  std::ifstream in(file);
  std::string all, l;
  int n = 0;
  while (std::getline(in, l)) {
    ++n;
    all += (n == line ? text : l) + "\n";
  }
  in.close();
  std::ofstream(file) << all;
}

std::string line_of(const std::filesystem::path& file, int line) {
  std::ifstream in(file);
  std::string l;
  for (int n = 0; n < line && std::getline(in, l); ++n) {
  }
  return l;
}

void check_error(const hal::kit::Result<Dataset>& r, const std::string& file_suffix, int line, const std::string& words) {
  REQUIRE_FALSE(r.ok());
  INFO(r.error().message());
  REQUIRE(r.error().where().size() >= file_suffix.size());
  CHECK(r.error().where().substr(r.error().where().size() - file_suffix.size()) == file_suffix);
  CHECK(r.error().line() == line);
  CHECK(r.error().reason().find(words) != std::string::npos);
}

}  // namespace

TEST_CASE("scan0 tracker0 and baro0 round-trip through the writer and the reader") {
  ScratchDir dir;
  const Dataset d = with_sensor_streams();
  const auto r = read_euroc(write(dir, d));
  REQUIRE(r.ok());
  const Dataset& e = r.value();

  REQUIRE(e.laser.present);
  CHECK(e.laser.T_BL.matrix().isApprox(d.laser.T_BL.matrix(), 1e-12));
  CHECK(e.laser.rate_hz == 10.0);
  CHECK(e.laser.beams == 11);
  CHECK(e.laser.angle_min == d.laser.angle_min);
  CHECK(e.laser.angle_increment == d.laser.angle_increment);
  CHECK(e.laser.min_range == 0.02);
  CHECK(e.laser.max_range == 5.6);
  REQUIRE(e.laser.mirror_count == 2);
  for (int k = 0; k < 2; ++k) {
    CHECK(e.laser.mirror[k].first_beam == d.laser.mirror[k].first_beam);
    CHECK(e.laser.mirror[k].last_beam == d.laser.mirror[k].last_beam);
    CHECK(e.laser.mirror[k].origin_B.isApprox(d.laser.mirror[k].origin_B, 1e-12));
    CHECK(e.laser.mirror[k].direction_B.isApprox(d.laser.mirror[k].direction_B, 1e-12));
    CHECK(e.laser.mirror[k].range_offset == d.laser.mirror[k].range_offset);
  }

  REQUIRE(e.scans.size() == 4);
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(e.scans[k].t == d.scans[k].t);
    REQUIRE(e.scans[k].ranges.size() == 11);
    for (std::size_t i = 0; i < 11; ++i) {
      if (i == 5 || i == 6) {
        CHECK(std::isnan(e.scans[k].ranges[i]));  // NaN and 0 both go out as 0 mm and come back as NaN
      } else {
        // Written in whole mm.
        CHECK(e.scans[k].ranges[i] == Approx(d.scans[k].ranges[i]).margin(0.0005));
        const double mm = std::round(static_cast<double>(d.scans[k].ranges[i]) * 1000.0);
        CHECK(e.scans[k].ranges[i] == static_cast<float>(mm / 1000.0));  // the float nearest to the mm value
      }
    }
  }
  REQUIRE(e.tracker.size() == 3);
  CHECK(e.tracker[2].t == d.tracker[2].t);
  CHECK(e.tracker[2].arrival == d.tracker[2].arrival);
  CHECK(e.tracker[2].p.isApprox(d.tracker[2].p, 1e-9));
  CHECK(e.tracker[2].sigma == Approx(0.005));
  REQUIRE(e.baro.size() == 6);
  CHECK(e.baro[4].t == d.baro[4].t);
  CHECK(e.baro[4].height == Approx(12.54));
}

TEST_CASE("scan0 tracker0 and baro0 are optional and absent means empty") {
  ScratchDir dir;
  Dataset d = with_sensor_streams();
  d.laser = LaserCalibration{};
  d.scans.clear();
  d.tracker.clear();
  d.baro.clear();
  const auto r = read_euroc(write(dir, d));
  REQUIRE(r.ok());
  CHECK_FALSE(std::filesystem::exists(dir.path() / "mav0" / "scan0"));
  CHECK_FALSE(r.value().laser.present);
  CHECK(r.value().scans.empty());
  CHECK(r.value().tracker.empty());
  CHECK(r.value().baro.empty());
}

TEST_CASE("a laser with no mirrors round-trips with mirror_count 0") {
  ScratchDir dir;
  Dataset d = with_sensor_streams();
  d.laser.mirror_count = 0;
  const auto r = read_euroc(write(dir, d));
  REQUIRE(r.ok());
  CHECK(r.value().laser.present);
  CHECK(r.value().laser.mirror_count == 0);
}

TEST_CASE("the writer refuses a scan whose range count disagrees with the calibration") {
  ScratchDir dir;
  Dataset d = with_sensor_streams();
  d.scans[1].ranges.pop_back();
  auto w = write_euroc(dir.path().string(), d, [](std::size_t, const std::string& path) {
    std::ofstream(path) << "png";
    return true;
  });
  REQUIRE_FALSE(w.ok());
  CHECK(w.error().reason().find("10 ranges") != std::string::npos);
}

TEST_CASE("a malformed scan0 tracker0 or baro0 gets an error naming the file and the line") {
  ScratchDir dir;
  write(dir, with_sensor_streams());
  const auto mav0 = dir.path() / "mav0";
  const auto scans = mav0 / "scan0" / "data.csv";
  const auto tracker = mav0 / "tracker0" / "data.csv";
  const auto baro = mav0 / "baro0" / "data.csv";
  const auto read = [&] { return read_euroc(dir.path().string()); };

  SECTION("garbage in a range") {
    replace_line(scans, 3, "1100000000,1000,1123,abc,1370,1494,0,0,1864,1987,2111,2234");
    check_error(read(), "scan0/data.csv", 3, "field 4");
  }
  SECTION("a range in metres instead of integer mm") {
    replace_line(scans, 2, "1000000000,1.0,1123,1247,1370,1494,0,0,1864,1987,2111,2234");
    check_error(read(), "scan0/data.csv", 2, "integer mm");
  }
  SECTION("a negative range") {
    replace_line(scans, 2, "1000000000,-5,1123,1247,1370,1494,0,0,1864,1987,2111,2234");
    check_error(read(), "scan0/data.csv", 2, "integer mm");
  }
  SECTION("a scan with fewer ranges than sensor.yaml's beams") {
    replace_line(scans, 4, "1200000000,1000,1123,1247,1370,1494,0,0,1864,1987,2111");
    check_error(read(), "scan0/data.csv", 4, "11 ranges");
  }
  SECTION("a scan with more ranges than sensor.yaml's beams") {
    replace_line(scans, 4, line_of(scans, 4) + ",5");
    check_error(read(), "scan0/data.csv", 4, "found 13 fields");
  }
  SECTION("sensor.yaml says a different beam count than the scans hold") {
    const auto yaml = mav0 / "scan0" / "sensor.yaml";
    int line = 1;
    while (line_of(yaml, line) != "beams: 11") ++line;
    replace_line(yaml, line, "beams: 12");
    check_error(read(), "scan0/data.csv", 2, "12 ranges");
  }
  SECTION("scan timestamps that do not increase") {
    replace_line(scans, 3, line_of(scans, 2));
    check_error(read(), "scan0/data.csv", 3, "does not increase");
  }
  SECTION("a bad scan timestamp") {
    replace_line(scans, 2, "1e9,1000,1123,1247,1370,1494,0,0,1864,1987,2111,2234");
    check_error(read(), "scan0/data.csv", 2, "timestamp");
  }
  SECTION("scan0 without its sensor.yaml") {
    std::filesystem::remove(mav0 / "scan0" / "sensor.yaml");
    check_error(read(), "scan0/sensor.yaml", 0, "cannot open");
  }
  SECTION("scan0 without data.csv") {
    std::filesystem::remove(scans);
    check_error(read(), "scan0/data.csv", 0, "cannot open");
  }
  SECTION("scan0 with no scans") {
    std::ofstream(scans) << "#timestamp [ns], r_0 .. r_10 [mm]\n";
    check_error(read(), "scan0/data.csv", 0, "no data");
  }
  SECTION("a tracker fix that arrives before it was measured") {
    replace_line(tracker, 3, "1100000000,1099999999,2.25,-2.5,1.125,0.005");
    check_error(read(), "tracker0/data.csv", 3, "arrival");
  }
  SECTION("a tracker line with a column missing") {
    replace_line(tracker, 2, "1000000000,1070000000,1.25,-2.5,1.125");
    check_error(read(), "tracker0/data.csv", 2, "expected 6 fields");
  }
  SECTION("a tracker line with an extra column") {
    replace_line(tracker, 2, "1000000000,1070000000,1.25,-2.5,1.125,0.005,7");
    check_error(read(), "tracker0/data.csv", 2, "found 7");
  }
  SECTION("garbage in a tracker position") {
    replace_line(tracker, 2, "1000000000,1070000000,1.25,nan,1.125,0.005");
    check_error(read(), "tracker0/data.csv", 2, "field 4");
  }
  SECTION("a tracker fix with zero sigma") {
    replace_line(tracker, 2, "1000000000,1070000000,1.25,-2.5,1.125,0");
    check_error(read(), "tracker0/data.csv", 2, "sigma");
  }
  SECTION("tracker times that do not increase") {
    replace_line(tracker, 4, "1100000000,1180000000,3.25,-2.5,1.125,0.005");
    check_error(read(), "tracker0/data.csv", 4, "does not increase");
  }
  SECTION("a bad tracker arrival time") {
    replace_line(tracker, 2, "1000000000,soon,1.25,-2.5,1.125,0.005");
    check_error(read(), "tracker0/data.csv", 2, "arrival");
  }
  SECTION("garbage in baro0") {
    replace_line(baro, 5, "1060000000,12.5m");
    check_error(read(), "baro0/data.csv", 5, "field 2");
  }
  SECTION("a baro line with an extra column") {
    replace_line(baro, 5, "1060000000,12.5,0.1");
    check_error(read(), "baro0/data.csv", 5, "expected 2 fields");
  }
  SECTION("a baro line without the height") {
    replace_line(baro, 5, "1060000000");
    check_error(read(), "baro0/data.csv", 5, "at least 2 fields");
  }
  SECTION("baro times that do not increase") {
    replace_line(baro, 5, "1040000000,12.5");
    check_error(read(), "baro0/data.csv", 5, "does not increase");
  }
}

TEST_CASE("a malformed scan0 sensor.yaml gets an error naming the key's line") {
  ScratchDir dir;
  const std::string good = laser_yaml(urg_like());
  const auto reads_ok = read_laser_yaml(dir.file("good.yaml", good));
  REQUIRE(reads_ok.ok());
  CHECK(reads_ok.value().present);
  auto refuse = [&](const std::string& from, const std::string& to, const std::string& words) {
    std::string text = good;
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
    const auto r = read_laser_yaml(dir.file("bad.yaml", text));
    REQUIRE_FALSE(r.ok());
    INFO(r.error().message());
    CHECK(r.error().reason().find(words) != std::string::npos);
    return r.error().line();
  };
  SECTION("beams not an integer") {
    const auto lines_before = std::count(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.find("beams: 11")), '\n');
    CHECK(refuse("beams: 11", "beams: 11.5", "beams") == lines_before + 1);
  }
  SECTION("beams missing") { CHECK(refuse("beams: 11\n", "", "missing key 'beams'") == 0); }
  SECTION("a mirror sector beyond the scan") { refuse("beams: [8, 10]", "beams: [8, 11]", "< beams"); }
  SECTION("a mirror sector backwards") { refuse("beams: [8, 10]", "beams: [10, 8]", "first <= last"); }
  SECTION("two mirror sectors sharing beams") { refuse("beams: [8, 10]", "beams: [2, 10]", "share beams"); }
  SECTION("three mirrors") { refuse("mirror_count: 2", "mirror_count: 3", "mirror_count"); }
  SECTION("a mirror declared but not described") { refuse("mirror1:", "mirrorX:", "mirror1.beams"); }
  SECTION("a mirror direction that is not unit") { refuse("direction_B: [0, 0, -1]", "direction_B: [0, 0, -2]", "unit"); }
  SECTION("a negative range offset") { refuse("range_offset: 0.05\n", "range_offset: -0.05\n", "negative"); }
  SECTION("max_range below min_range") { refuse("max_range: 5.6", "max_range: 0.01", "min_range < max_range"); }
  SECTION("a zero angle increment") { refuse("angle_increment: 0.0061", "angle_increment: 0 #", "angle_increment"); }
  SECTION("T_BL not rigid") { refuse("data: [1,", "data: [2,", "T_BL is not a rigid transform"); }
  SECTION("rate not positive") { refuse("rate_hz: 10", "rate_hz: -10", "rate_hz"); }
}
