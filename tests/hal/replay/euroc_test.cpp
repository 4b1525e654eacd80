#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "hal/replay/euroc.hpp"
#include "scratch_dir.hpp"

using namespace hal::replay;
using test_support::ScratchDir;

namespace {

Dataset small_dataset() {
  Dataset d;
  d.camera.width = 752;
  d.camera.height = 480;
  d.camera.rate_hz = 20.0;
  d.camera.fu = 458.654;
  d.camera.fv = 457.296;
  d.camera.cu = 367.215;
  d.camera.cv = 248.375;
  d.camera.k1 = -0.28340811;
  d.camera.k2 = 0.07395907;
  d.camera.p1 = 0.00019359;
  d.camera.p2 = 1.76187114e-05;
  d.camera.T_BS.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  d.camera.T_BS.translation() = Eigen::Vector3d(0.05, -0.02, -0.1);
  for (int k = 0; k < 3; ++k) d.frames.push_back({1'000'000'000 + k * 50'000'000LL, ""});
  for (int k = 0; k < 40; ++k) {
    const hal::TimeNs t = 990'000'000 + k * 5'000'000LL;
    d.attitude.push_back({t, 0.01 * k, -0.02 * k, 2.9 + 0.01 * k - (k > 24 ? 6.283185307179586 : 0.0)});
    d.height.push_back({t, 1.2 + 0.001 * k});
    d.imu.push_back({t, {0.1, 0.2, 0.3 + k}, {0.0, 0.1, 9.81}});
    PoseSample p;
    p.t = t;
    p.p = {0.1 * k, 0.2, 1.2};
    p.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitZ()));
    d.groundtruth.push_back(p);
  }
  return d;
}

std::string write_small(const ScratchDir& dir) {
  const auto d = small_dataset();
  auto w = write_euroc(dir.path().string(), d, [](std::size_t, const std::string& path) {
    std::ofstream(path) << "png";
    return true;
  });
  REQUIRE(w.ok());
  return dir.path().string();
}

// The small dataset with its attitude0 yaw changed by `change`, written under `dir`.
template <class Change>
std::string write_with_yaw(const ScratchDir& dir, Change change) {
  auto d = small_dataset();
  for (std::size_t k = 0; k < d.attitude.size(); ++k) change(k, d.attitude[k].yaw);
  auto w = write_euroc(dir.path().string(), d, [](std::size_t, const std::string& path) {
    std::ofstream(path) << "png";
    return true;
  });
  REQUIRE(w.ok());
  return dir.path().string();
}

// Replaces line `line` (1-based) of a file.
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

void check_error(const hal::kit::Result<Dataset>& r, const std::string& file_suffix, int line, const std::string& words) {
  REQUIRE_FALSE(r.ok());
  INFO(r.error().message());
  CHECK(r.error().where().size() >= file_suffix.size());
  CHECK(r.error().where().substr(r.error().where().size() - file_suffix.size()) == file_suffix);
  CHECK(r.error().line() == line);
  CHECK(r.error().reason().find(words) != std::string::npos);
}

}  // namespace

TEST_CASE("an EuRoC-style folder round-trips through the writer and the reader") {
  ScratchDir dir;
  const auto d = small_dataset();
  const auto r = read_euroc(write_small(dir));
  REQUIRE(r.ok());
  const Dataset& e = r.value();
  CHECK(e.camera.width == 752);
  CHECK(e.camera.height == 480);
  CHECK(e.camera.fu == Approx(d.camera.fu));
  CHECK(e.camera.cv == Approx(d.camera.cv));
  CHECK(e.camera.k1 == Approx(d.camera.k1));
  CHECK(e.camera.p2 == Approx(d.camera.p2));
  CHECK(e.camera.rate_hz == Approx(20.0));
  CHECK(e.camera.T_BS.matrix().isApprox(d.camera.T_BS.matrix(), 1e-12));
  REQUIRE(e.frames.size() == 3);
  CHECK(e.frames[1].t == d.frames[1].t);
  CHECK(std::filesystem::exists(e.frames[1].path));
  REQUIRE(e.attitude.size() == 40);
  CHECK(e.attitude[30].yaw == Approx(d.attitude[30].yaw));
  CHECK(e.height[7].height == Approx(d.height[7].height));
  REQUIRE(e.imu.size() == 40);
  CHECK(e.imu[5].gyro.z() == Approx(5.3));
  CHECK(e.imu[5].accel.z() == Approx(9.81));
  REQUIRE(e.groundtruth.size() == 40);
  CHECK(e.groundtruth[10].p.x() == Approx(1.0));
  CHECK(e.groundtruth[10].q.angularDistance(d.groundtruth[10].q) < 1e-9);
  CHECK(e.repairs.empty());
  // load_dataset recognises the format from the folder.
  const auto any = load_dataset(dir.path().string());
  REQUIRE(any.ok());
  CHECK(any.value().format == DatasetFormat::euroc);
}

TEST_CASE("imu0 and ground truth are optional in an EuRoC folder") {
  ScratchDir dir;
  write_small(dir);
  std::filesystem::remove_all(dir.path() / "mav0" / "imu0");
  std::filesystem::remove_all(dir.path() / "mav0" / "state_groundtruth_estimate0");
  const auto r = read_euroc(dir.path().string());
  REQUIRE(r.ok());
  CHECK(r.value().imu.empty());
  CHECK(r.value().groundtruth.empty());
}

TEST_CASE("a malformed EuRoC folder gets an error naming the file and the line") {
  ScratchDir dir;
  write_small(dir);
  const auto mav0 = dir.path() / "mav0";
  SECTION("bad timestamp in cam0/data.csv") {
    replace_line(mav0 / "cam0" / "data.csv", 3, "10x5,foo.png");
    check_error(read_euroc(dir.path().string()), "cam0/data.csv", 3, "timestamp");
  }
  SECTION("an image listed in data.csv is missing") {
    replace_line(mav0 / "cam0" / "data.csv", 2, "1000000000,missing.png");
    check_error(read_euroc(dir.path().string()), "cam0/data.csv", 2, "missing");
  }
  SECTION("a non-number in attitude0") {
    replace_line(mav0 / "attitude0" / "data.csv", 5, "1005000000,0.1,abc,0.3");
    check_error(read_euroc(dir.path().string()), "attitude0/data.csv", 5, "field 3");
  }
  SECTION("too few fields in height0") {
    replace_line(mav0 / "height0" / "data.csv", 4, "1000000000");
    check_error(read_euroc(dir.path().string()), "height0/data.csv", 4, "at least 2 fields");
  }
  SECTION("timestamps going backwards in imu0") {
    replace_line(mav0 / "imu0" / "data.csv", 6, "1,0,0,0,0,0,9.8");
    check_error(read_euroc(dir.path().string()), "imu0/data.csv", 6, "does not increase");
  }
  SECTION("an accelerometer in gravity's sign (sFly's convention) is refused, saying so") {
    const auto d = small_dataset();
    std::ofstream imu(mav0 / "imu0" / "data.csv");
    imu << "#timestamp,w_x,w_y,w_z,a_x,a_y,a_z\n";
    for (const auto& s : d.imu) imu << s.t << ",0,0,0,0.1,0.0,-9.81\n";
    imu.close();
    check_error(read_euroc(dir.path().string()), "imu0/data.csv", 0, "gravity's sign");
  }
  SECTION("an accelerometer in g instead of m/s^2 is refused, saying so") {
    const auto d = small_dataset();
    std::ofstream imu(mav0 / "imu0" / "data.csv");
    imu << "#timestamp,w_x,w_y,w_z,a_x,a_y,a_z\n";
    for (const auto& s : d.imu) imu << s.t << ",0,0,0,0.0,0.0,1.0\n";
    imu.close();
    check_error(read_euroc(dir.path().string()), "imu0/data.csv", 0, "not m/s^2");
  }
  SECTION("a non-unit quaternion in the ground truth") {
    replace_line(mav0 / "state_groundtruth_estimate0" / "data.csv", 2, "990000000,0,0,1,2,0,0,0");
    check_error(read_euroc(dir.path().string()), "state_groundtruth_estimate0/data.csv", 2, "unit");
  }
  SECTION("a truncated file (partial dataset)") {
    std::filesystem::remove(mav0 / "height0" / "data.csv");
    check_error(read_euroc(dir.path().string()), "height0/data.csv", 0, "cannot open");
  }
  SECTION("an empty stream") {
    std::ofstream(mav0 / "attitude0" / "data.csv") << "#timestamp [ns],roll,pitch,yaw\n";
    check_error(read_euroc(dir.path().string()), "attitude0/data.csv", 0, "no data");
  }
}

TEST_CASE("a malformed sensor.yaml gets an error naming the key's line") {
  ScratchDir dir;
  SECTION("intrinsics missing") {
    const auto f = dir.file("s.yaml", "T_BS:\n  cols: 4\n  rows: 4\n  data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n"
                                      "rate_hz: 20\nresolution: [752, 480]\n");
    const auto r = read_camera_yaml(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().reason().find("intrinsics") != std::string::npos);
  }
  SECTION("T_BS not rigid") {
    const auto f = dir.file("s.yaml", "rate_hz: 20\nT_BS:\n  cols: 4\n  rows: 4\n  data: [2,0,0,0, 0,1,0,0,\n"
                                      "    0,0,1,0, 0,0,0,1]\nresolution: [752, 480]\nintrinsics: [1,1,1,1]\n");
    const auto r = read_camera_yaml(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 5);
    CHECK(r.error().reason().find("rigid") != std::string::npos);
  }
  SECTION("a list with too few numbers") {
    const auto f = dir.file("s.yaml", "T_BS:\n  data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\nrate_hz: 20\n"
                                      "resolution: [752, 480]\nintrinsics: [458.6, 457.3, 367.2]\n");
    const auto r = read_camera_yaml(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 5);
    CHECK(r.error().reason().find("needs 4") != std::string::npos);
  }
  SECTION("an unterminated list") {
    const auto f = dir.file("s.yaml", "rate_hz: 20\nintrinsics: [1, 2,\n  3, 4\n");
    const auto r = read_camera_yaml(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 2);
    CHECK(r.error().reason().find("unterminated") != std::string::npos);
  }
  SECTION("an unsupported distortion model") {
    const auto f = dir.file("s.yaml", "T_BS:\n  data: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\nrate_hz: 20\n"
                                      "resolution: [752, 480]\nintrinsics: [1, 1, 1, 1]\ndistortion_model: equidistant\n");
    const auto r = read_camera_yaml(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 6);
  }
}

TEST_CASE("a folder of neither format is refused with a reason") {
  ScratchDir dir;
  dir.file("readme.txt", "nothing");
  const auto r = load_dataset(dir.path().string());
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().reason().find("neither") != std::string::npos);
  CHECK_FALSE(load_dataset((dir.path() / "nope").string()).ok());
}

TEST_CASE("an unwrapped attitude yaw is read as recorded, with no repair") {
  ScratchDir dir;
  // 2.9 rad rising to 3.29: past pi without a wrap, every step one motion can make.
  const auto r = read_euroc(write_with_yaw(dir, [](std::size_t k, double& yaw) { yaw = 2.9 + 0.01 * static_cast<double>(k); }));
  REQUIRE(r.ok());
  CHECK(r.value().repairs.empty());
  CHECK(r.value().attitude[35].yaw == Approx(3.25));
}

TEST_CASE("an attitude yaw sample no motion can make is repaired and reported with its span, or kept when repair is off") {
  ScratchDir dir;
  const std::string path = write_with_yaw(dir, [](std::size_t k, double& yaw) {
    if (k == 10) yaw += 2.5;  // 2.5 rad in 5 ms
  });
  const double written = small_dataset().attitude[10].yaw + 2.5;
  const auto fixed = read_euroc(path);
  REQUIRE(fixed.ok());
  REQUIRE(fixed.value().repairs.size() == 1);
  CHECK(fixed.value().repairs[0] ==
        "attitude0 yaw: 1 impossible samples, 1 replaced in 1 span(s) [sample index first..last: 10..10]");
  CHECK(fixed.value().attitude[10].yaw == Approx(small_dataset().attitude[10].yaw).margin(1e-6));

  ReadOptions off;
  off.repair_angles = false;
  const auto kept = load_dataset(path, off);
  REQUIRE(kept.ok());
  REQUIRE(kept.value().repairs.size() == 1);
  CHECK(kept.value().repairs[0] ==
        "attitude0 yaw: 1 impossible samples, 1 would be replaced in 1 span(s) [sample index first..last: 10..10], "
        "left as recorded (repair off)");
  CHECK(kept.value().attitude[10].yaw == Approx(written).margin(1e-6));
}

TEST_CASE("a stream that covers clearly less time than the others is named with its span") {
  // 32 s of ground truth and attitude at 10 Hz; the camera's frames over some of it.
  Dataset d;
  for (int k = 0; k <= 320; ++k) {
    const hal::TimeNs t = k * 100'000'000LL;
    PoseSample p;
    p.t = t;
    d.groundtruth.push_back(p);
    d.attitude.push_back({t, 0.0, 0.0, 0.0});
  }
  auto frames_until = [&d](double end_s) {
    d.frames.clear();
    for (hal::TimeNs t = 0; t <= static_cast<hal::TimeNs>(end_s * 1e9); t += 50'000'000LL) d.frames.push_back({t, ""});
  };
  frames_until(2.0);  // the case: 2 s of a 32 s ground truth
  const auto short_camera = coverage_warnings(d);
  REQUIRE(short_camera.size() == 1);
  CHECK(short_camera[0] == "cam0 covers 2.0 s (0.000..2.000 s) of the 32.0 s of attitude0 (0.000..32.000 s)");
  frames_until(28.0);  // 4 s short: more than 10 % and more than a second
  CHECK(coverage_warnings(d).size() == 1);
  frames_until(31.5);  // half a second short: an end trimmed, no news
  CHECK(coverage_warnings(d).empty());
  // A short dataset whose streams differ by a render's padding (the small one: 0.1 s of 0.195 s).
  CHECK(coverage_warnings(small_dataset()).empty());
}
