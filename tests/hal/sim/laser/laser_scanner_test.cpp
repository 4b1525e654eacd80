// The simulated URG against geometry worked out by hand.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "firmware/sim/sim_description.hpp"
#include "estimation/laser/mirror_height.hpp"
#include "hal/replay/euroc.hpp"
#include "hal/sim/laser/laser_scanner.hpp"
#include "tests/hal/replay/scratch_dir.hpp"

using namespace hal::sim::laser;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Walls at x = -10 and 3, y = -10 and 10; floor, ceiling at 4 m; nothing else.
CargoHold wall_ahead() {
  CargoHold h;
  h.x0 = -10;
  h.x1 = 3;
  h.y0 = -10;
  h.y1 = 10;
  h.ceiling = 4;
  return h;
}

// Body at `p` with roll, pitch, yaw (R = Rz Ry Rx).
Eigen::Isometry3d body(const Eigen::Vector3d& p, double roll = 0, double pitch = 0, double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

ScannerModel noiseless() {
  ScannerModel m = firmware::sim::simulated_urg(firmware::builtin_vehicle());
  m.noise.dropout = 0.0;
  return m;
}

constexpr int kAhead = 384;  // step straight ahead
constexpr int kLeft = 640;   // 90 degrees to the left

}  // namespace

TEST_CASE("the Pelican URG has the URG-04LX geometry and two mirror sectors at the ends of its field of view") {
  const ScannerModel m = firmware::sim::simulated_urg(firmware::builtin_vehicle());
  const auto& c = m.calibration;
  CHECK(c.beams == 769);
  CHECK(c.angle_min == Approx(-135 * kDeg));
  CHECK(c.angle_increment == Approx(360.0 / 1024 * kDeg));
  CHECK(c.rate_hz == 10.0);
  CHECK(c.max_range == 5.6);
  CHECK(m.first_measured == 44);
  CHECK(m.last_measured == 725);
  REQUIRE(c.mirror_count == 2);
  CHECK(c.mirror[0].first_beam == 44);
  CHECK(c.mirror[1].last_beam == 724);
  for (int k = 0; k < 2; ++k) {
    // 5 cm from the scanner, in the scan plane, pointing down.
    CHECK((c.mirror[k].origin_B - c.T_BL.translation()).norm() == Approx(0.05));
    CHECK(c.mirror[k].origin_B.z() == Approx(c.T_BL.translation().z()));
    CHECK(c.mirror[k].direction_B.isApprox(Eigen::Vector3d(0, 0, -1)));
    CHECK(c.mirror[k].range_offset == 0.05);
  }
  // Symmetric about the forward axis.
  CHECK(c.mirror[0].origin_B.y() == Approx(-c.mirror[1].origin_B.y()));
  CHECK(c.mirror[0].origin_B.x() == Approx(c.mirror[1].origin_B.x()));
}

TEST_CASE("a level scanner facing a wall reads its distance ahead and its slant distance off axis") {
  const LaserScanner s(noiseless());
  const auto T = body({1.0, 0.0, 1.2});
  // Scanner at x = 1 (no x offset), wall at x = 3.
  CHECK(s.exact_range(wall_ahead(), T, kAhead) == Approx(2.0).margin(1e-12));
  // Step 384 + 85: 85 * 360/1024 = 29.88 degrees off axis.
  const double a = 85 * 2 * std::numbers::pi / 1024;
  CHECK(s.exact_range(wall_ahead(), T, kAhead + 85) == Approx(2.0 / std::cos(a)).margin(1e-12));
  // Left: the wall at y = 10 is beyond 5.6 m, so no return.
  CHECK(std::isnan(s.exact_range(wall_ahead(), T, kLeft)));
  // Yawed by 90 degrees to the right, the left beam faces the wall.
  CHECK(s.exact_range(wall_ahead(), body({1.0, 0.0, 1.2}, 0, 0, -90 * kDeg), kLeft) == Approx(2.0).margin(1e-9));
}

TEST_CASE("a scanner pitched down meets the floor at the scanner's height over the sine of the pitch") {
  const LaserScanner s(noiseless());
  CargoHold far = wall_ahead();
  far.x1 = 20;
  const double pitch = 20 * kDeg;  // nose down (Ry of a positive angle turns x toward -z)
  const auto T = body({0.0, 0.0, 1.0}, 0, pitch);
  // The scanner sits 5 cm above the body origin on the body's z: 1 + 0.05 cos(20 deg) = 1.046985 m high.
  const double h = 1.0 + 0.05 * std::cos(pitch);
  CHECK(s.exact_range(far, T, kAhead) == Approx(h / std::sin(pitch)).margin(1e-9));  // 3.0612 m
  CHECK(s.exact_range(far, T, kAhead) == Approx(3.0612).margin(1e-4));
  // The beam to the left stays level (the pitch axis is along it): the y = 10 wall is out of range.
  CHECK(std::isnan(s.exact_range(far, T, kLeft)));
  // Rolled right by 20 degrees the left beam goes up instead and meets the ceiling at 4 m.
  const auto R = body({0.0, 0.0, 3.0}, 20 * kDeg, 0);
  const double hs = 3.0 + 0.05 * std::cos(20 * kDeg);
  CHECK(s.exact_range(far, R, kLeft) == Approx((4.0 - hs) / std::sin(20 * kDeg)).margin(1e-9));
}

TEST_CASE("a beam meeting the floor at grazing incidence gets no return") {
  const LaserScanner s(noiseless());
  CargoHold far = wall_ahead();
  far.x1 = 20;
  // 8 degrees of pitch at 0.5 m: the floor at 0.55 / sin 8 = 3.95 m, within range, but 82 degrees from its normal.
  CHECK(std::isnan(s.exact_range(far, body({0, 0, 0.5}, 0, 8 * kDeg), kAhead)));
  // 12 degrees: 78 degrees from the normal, returned, at 0.5489 / sin 12.
  CHECK(s.exact_range(far, body({0, 0, 0.5}, 0, 12 * kDeg), kAhead) ==
        Approx((0.5 + 0.05 * std::cos(12 * kDeg)) / std::sin(12 * kDeg)).margin(1e-9));
}

TEST_CASE("a mirror beam reads the mirror's height over the cosine of the tilt plus the mirror offset") {
  const ScannerModel m = noiseless();
  const LaserScanner s(m);
  const auto& mb = m.calibration.mirror[0];
  const int beam = (mb.first_beam + mb.last_beam) / 2;
  // Level at 1.3 m: the mirror is 1.35 m above the floor, plus the 5 cm to the mirror.
  CHECK(s.exact_range(wall_ahead(), body({0, 0, 1.3}), beam) == Approx(1.40).margin(1e-12));
  // Rolled by 10 degrees: the mirror's height is 1.3 + sin(10) y_m + cos(10) z_m, the ray 10 degrees off vertical.
  const double roll = 10 * kDeg;
  const double mirror_height = 1.3 + std::sin(roll) * mb.origin_B.y() + std::cos(roll) * mb.origin_B.z();
  CHECK(s.exact_range(wall_ahead(), body({0, 0, 1.3}, roll), beam) ==
        Approx(mirror_height / std::cos(roll) + 0.05).margin(1e-12));
  // Every beam of the sector reads the same deflected ray; the other sector too when level.
  CHECK(s.exact_range(wall_ahead(), body({0, 0, 1.3}), mb.first_beam) == Approx(1.40).margin(1e-12));
  CHECK(s.exact_range(wall_ahead(), body({0, 0, 1.3}), 700) == Approx(1.40).margin(1e-12));
  // Over a 10 cm plate, 10 cm shorter.
  CargoHold plate = wall_ahead();
  plate.plates.push_back({{-1, -1, 0}, {1, 1, 0.1}});
  CHECK(s.exact_range(plate, body({0, 0, 1.3}), beam) == Approx(1.30).margin(1e-12));
}

TEST_CASE("steps outside 44 to 725 never return and mirror beams never see the walls") {
  const LaserScanner s(firmware::sim::simulated_urg(firmware::builtin_vehicle()));
  const auto scan = s.scan(wall_ahead(), 5, body({1, 0, 1.2}), 3);
  REQUIRE(scan.ranges.size() == 769);
  CHECK(scan.t == 5);
  for (int i = 0; i < 44; ++i) CHECK(std::isnan(scan.ranges[static_cast<std::size_t>(i)]));
  for (int i = 726; i < 769; ++i) CHECK(std::isnan(scan.ranges[static_cast<std::size_t>(i)]));
  int mirror_returns = 0;
  for (int i = 44; i <= 76; ++i) {
    const float r = scan.ranges[static_cast<std::size_t>(i)];
    if (std::isfinite(r)) {
      ++mirror_returns;
      CHECK(r == Approx(1.3).margin(0.05));  // 1.25 m below the mirror + 5 cm to it; noise 1.3 cm
    }
  }
  CHECK(mirror_returns >= 30);
}

TEST_CASE("scan noise has sigma max of 1 cm and 1 percent of the range and is the same for the same seed") {
  const LaserScanner s(firmware::sim::simulated_urg(firmware::builtin_vehicle()));
  const CargoHold h = wall_ahead();
  auto stats = [&](double x, int beam) {
    double sum = 0, sq = 0;
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 600; ++seed) {
      const float r = s.scan(h, 0, body({x, 0, 1.2}), seed).ranges[static_cast<std::size_t>(beam)];
      if (!std::isfinite(r)) continue;
      const double e = static_cast<double>(r) - (3.0 - x);
      sum += e;
      sq += e * e;
      ++n;
    }
    const double mean = sum / n;
    return std::pair{mean, std::sqrt(sq / n - mean * mean)};
  };
  const auto [mean_near, sigma_near] = stats(2.5, kAhead);  // 0.5 m: the 1 cm floor
  CHECK(std::abs(mean_near) < 0.002);
  CHECK(sigma_near == Approx(0.01).epsilon(0.12));
  const auto [mean_far, sigma_far] = stats(-2.0, kAhead);  // 5 m: 5 cm
  CHECK(std::abs(mean_far) < 0.01);
  CHECK(sigma_far == Approx(0.05).epsilon(0.12));

  const auto a = s.scan(h, 0, body({0, 0, 1.2}), 42), b = s.scan(h, 0, body({0, 0, 1.2}), 42),
             c = s.scan(h, 0, body({0, 0, 1.2}), 43);
  int same = 0, differ = 0;
  for (std::size_t i = 0; i < a.ranges.size(); ++i) {
    const bool both_nan = std::isnan(a.ranges[i]) && std::isnan(b.ranges[i]);
    same += both_nan || a.ranges[i] == b.ranges[i] ? 1 : 0;
    differ += std::isfinite(a.ranges[i]) && a.ranges[i] != c.ranges[i] ? 1 : 0;
  }
  CHECK(same == 769);
  CHECK(differ > 300);
}

TEST_CASE("the mirror sectors of sensor.yaml map onto MirrorHeightConfig and give back the true height") {
  // Write the calibration, read it back, build the consumer's configuration field by field.
  test_support::ScratchDir dir;
  const auto read = hal::replay::read_laser_yaml(dir.file("sensor.yaml", hal::replay::laser_yaml(firmware::sim::simulated_urg(firmware::builtin_vehicle()).calibration)));
  REQUIRE(read.ok());
  const auto& cal = read.value();
  estimation::laser::MirrorHeightConfig cfg;
  REQUIRE(cal.mirror_count == 2);
  for (int k = 0; k < 2; ++k) {
    cfg.sector[k] = {cal.mirror[k].first_beam, cal.mirror[k].last_beam, cal.mirror[k].origin_B,
                     cal.mirror[k].direction_B, cal.mirror[k].range_offset};
  }
  cfg.min_range = cal.min_range;
  cfg.max_range = cal.max_range;

  const LaserScanner s(firmware::sim::simulated_urg(firmware::builtin_vehicle()));
  CargoHold h = wall_ahead();
  double worst = 0.0;
  for (int k = 0; k < 40; ++k) {
    const double roll = (k % 5 - 2) * 4 * kDeg, pitch = (k % 7 - 3) * 3 * kDeg, z = 0.8 + 0.03 * k;
    estimation::laser::MirrorHeightEstimator est(cfg);
    const auto scan = s.scan(h, 0, body({0, 0, z}, roll, pitch, 0.3 * k), 100 + static_cast<std::uint64_t>(k));
    estimation::laser::ScanView view;
    view.ranges = scan.ranges;
    view.angle_min = cal.angle_min;
    view.angle_increment = cal.angle_increment;
    const auto e = est.process(view, roll, pitch);
    REQUIRE(e.valid);
    CHECK(e.sectors_used == 2);
    worst = std::max(worst, std::abs(e.raw_height - z));
  }
  // 33 readings of 1 cm noise per sector: the mean is within a few mm.
  CHECK(worst < 0.006);
}
