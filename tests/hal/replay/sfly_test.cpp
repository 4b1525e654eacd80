#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "hal/replay/interpolation.hpp"
#include "hal/replay/sfly.hpp"
#include "scratch_dir.hpp"
#include "tests/support/skip.hpp"

using namespace hal::replay;
using hal::kit::wrap_angle;
using test_support::ScratchDir;
constexpr double kPi = std::numbers::pi;

namespace {
bool have_log() { return std::filesystem::exists(std::string(MAV_SFLY_DIR) + "/imu_1loopDown.txt"); }

const char* kImuHeader =
    "% imu test\n% units: ...\n% timestamp ax ay az gx gy gz roll pitch yaw\n\n";
const char* kViconHeader = "% vicon test\n% units: ...\n% timestamp x y z roll pitch yaw wx wy wz\n\n";

std::string imu_lines(int n) {
  std::string s;
  for (int k = 0; k < n; ++k) {
    char b[200];
    std::snprintf(b, sizeof b, "100.%06d  0.1 0.2 -9.8  0.01 0.02 0.3  0.05 -0.03 %f\n", k * 5000, 0.001 * k);
    s += b;
  }
  return s;
}
std::string vicon_lines(int n) {
  std::string s;
  for (int k = 0; k < n; ++k) {
    char b[200];
    std::snprintf(b, sizeof b, "100.%06d  %f 2.0 1.5  0.04 -0.02 %f  0.0 0.0 0.3\n", k * 5000, 0.01 * k, 0.0015 * k);
    s += b;
  }
  return s;
}
}  // namespace

TEST_CASE("the real sFly 1LoopDown log reads with both yaw defects repaired") {
  if (!have_log()) MAV_SKIP("no sFly log at " MAV_SFLY_DIR);
  const auto r = read_sfly(MAV_SFLY_DIR, "1loopDown");
  REQUIRE(r.ok());
  const Dataset& d = r.value();
  REQUIRE(d.groundtruth.size() == 6402);
  REQUIRE(d.attitude.size() == 6402);
  REQUIRE(d.imu.size() == 6402);
  CHECK(d.frames.empty());  // no images in this copy of the log
  CHECK(d.groundtruth.front().t == 1230816731201941000LL);
  REQUIRE(d.repairs.size() == 2);

  // Vicon yaw: no sample moves faster than the vehicle can turn, and the
  // unwrapped total is the integrated yaw rate (one full turn and a bit), not 0.
  double total = 0.0, worst_step = 0.0;
  for (std::size_t k = 1; k < d.groundtruth.size(); ++k) {
    const double y0 = rpy_from_quaternion(d.groundtruth[k - 1].q)[2];
    const double y1 = rpy_from_quaternion(d.groundtruth[k].q)[2];
    const double step = wrap_angle(y1 - y0);
    worst_step = std::max(worst_step, std::abs(step));
    total += step;
  }
  CHECK(worst_step < 0.02);  // 4 rad/s at most; the raw log has 1.6 rad in 5 ms
  CHECK(total == Approx(6.41).margin(0.05));

  // IMU yaw: sample 2967 (1.153 between 3.137 and -3.140) lies between its neighbours now.
  const double y2966 = d.attitude[2966].yaw, y2967 = d.attitude[2967].yaw, y2968 = d.attitude[2968].yaw;
  CHECK(std::abs(wrap_angle(y2967 - y2966)) < 0.01);
  CHECK(std::abs(wrap_angle(y2968 - y2967)) < 0.01);
  CHECK(std::abs(y2967) > 3.1);

  // The accelerometer is stored as specific force: +g on z in near-hover.
  CHECK(d.imu.front().accel.z() == Approx(9.875).margin(1e-6));
  // Height is the Vicon z; the onboard roll carries its known bias (about -2.3 deg).
  CHECK(d.height.front().height == Approx(1.664856));
  double droll = 0.0;
  for (std::size_t k = 0; k < d.attitude.size(); ++k) {
    droll += d.attitude[k].roll - rpy_from_quaternion(d.groundtruth[k].q)[0];
  }
  CHECK(droll / static_cast<double>(d.attitude.size()) * 180.0 / kPi == Approx(-2.3).margin(0.3));
}

TEST_CASE("an sFly folder with images, a timestamp list and K reads as frames") {
  ScratchDir dir;
  dir.file("imu_test.txt", std::string(kImuHeader) + imu_lines(100));
  dir.file("vicon_test.txt", std::string(kViconHeader) + vicon_lines(100));
  dir.file("camIntrinsicDown.txt", "% K\n400 0 376\n0 401 240\n0 0 1\n");
  dir.file("imagesUndistort_test.txt", "% t\n100.010\n100.060\n100.110\n");
  for (const char* n : {"img_0001.png", "img_0002.png", "img_0003.png"}) dir.file(std::string("imagesUndistort_test/") + n, "x");
  const auto r = load_dataset(dir.path().string());
  REQUIRE(r.ok());
  const Dataset& d = r.value();
  CHECK(d.format == DatasetFormat::sfly);
  REQUIRE(d.frames.size() == 3);
  CHECK(d.frames[1].t == 100'060'000'000LL);
  CHECK(d.frames[2].path.find("img_0003.png") != std::string::npos);
  CHECK(d.camera.fu == 400.0);
  CHECK(d.camera.fv == 401.0);
  CHECK(d.camera.cu == 376.0);
  CHECK(d.camera.rate_hz == Approx(20.0));
  CHECK(d.camera.k1 == 0.0);  // the images are undistorted
  // Camera looks down: its z axis is the body's -z.
  CHECK((d.camera.T_BS.linear() * Eigen::Vector3d::UnitZ()).z() == Approx(-1.0));
  CHECK(d.imu[3].accel.z() == Approx(9.8));
  CHECK(d.repairs.empty());
}

TEST_CASE("a malformed sFly log gets an error naming the file and the line") {
  ScratchDir dir;
  SECTION("garbage in the IMU log") {
    std::string imu = std::string(kImuHeader) + imu_lines(10);
    imu += "100.100000  0.1 zz -9.8  0.01 0.02 0.3  0.05 -0.03 0.1\n";  // line 4 + 10 + 1
    dir.file("imu_s.txt", imu);
    dir.file("vicon_s.txt", std::string(kViconHeader) + vicon_lines(10));
    const auto r = read_sfly(dir.path().string());
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().where().find("imu_s.txt") != std::string::npos);
    CHECK(r.error().line() == 15);
  }
  SECTION("roll in degrees, not radians") {
    dir.file("imu_s.txt", std::string(kImuHeader) + "100.0 0 0 -9.8 0 0 0 12.0 1.0 0.1\n");
    dir.file("vicon_s.txt", std::string(kViconHeader) + vicon_lines(10));
    const auto r = read_sfly(dir.path().string());
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 5);
    CHECK(r.error().reason().find("radians") != std::string::npos);
  }
  SECTION("a truncated Vicon line") {
    dir.file("imu_s.txt", std::string(kImuHeader) + imu_lines(10));
    dir.file("vicon_s.txt", std::string(kViconHeader) + vicon_lines(3) + "100.020000 1.0 2.0\n");
    const auto r = read_sfly(dir.path().string());
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().where().find("vicon_s.txt") != std::string::npos);
    CHECK(r.error().line() == 8);
  }
  SECTION("the Vicon log missing") {
    dir.file("imu_s.txt", std::string(kImuHeader) + imu_lines(10));
    const auto r = read_sfly(dir.path().string());
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().where().find("vicon_s.txt") != std::string::npos);
    CHECK(r.error().reason().find("cannot open") != std::string::npos);
  }
  SECTION("a frame list longer than the image folder") {
    dir.file("imu_s.txt", std::string(kImuHeader) + imu_lines(10));
    dir.file("vicon_s.txt", std::string(kViconHeader) + vicon_lines(10));
    dir.file("camIntrinsicDown.txt", "400 0 376\n0 401 240\n0 0 1\n");
    dir.file("imagesUndistort_s.txt", "100.0\n100.05\n");
    dir.file("imagesUndistort_s/a.png", "x");
    const auto r = read_sfly(dir.path().string());
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 2);
  }
  SECTION("a K that is not a camera matrix") {
    dir.file("imu_s.txt", std::string(kImuHeader) + imu_lines(10));
    dir.file("vicon_s.txt", std::string(kViconHeader) + vicon_lines(10));
    dir.file("camIntrinsicDown.txt", "400 0 376\n0 401 240\n");
    const auto r = read_sfly(dir.path().string());
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().where().find("camIntrinsicDown.txt") != std::string::npos);
  }
}
