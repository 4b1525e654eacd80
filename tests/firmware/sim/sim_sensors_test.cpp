// The simulated sensors of firmware/sim: what reaches the estimation loop's
// rings, and when, from the simulated vehicle's truth.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "firmware/sim/sim_sensors.hpp"

using firmware::sim::SensorRings;
using firmware::sim::SimSensorsConfig;
using firmware::sim::SimulatedSensors;

namespace {
constexpr hal::TimeNs kMs = 1'000'000;

struct Bench {
  hal::sim::SimVehicleConfig vehicle_cfg;
  hal::sim::SimulatedVehicle vehicle{vehicle_cfg, 7, 0};
  std::unique_ptr<SensorRings> rings = std::make_unique<SensorRings>();
  SimulatedSensors sensors;
  explicit Bench(double x, double y, const SimSensorsConfig& cfg = {})
      : sensors(cfg, vehicle_cfg.hold, {Eigen::Vector3d(x, y, 2.0)}, 7) {
    vehicle.place_on_floor(x, y, 0.3);
  }
  // Runs in 5 ms steps to `until`, handing each step's deliveries to `each`.
  template <typename F>
  void run(hal::TimeNs until, F&& each) {
    for (hal::TimeNs t = vehicle.truth().t + 5 * kMs; t <= until; t += 5 * kMs) {
      sensors.run_until(vehicle, t, *rings);
      each(t);
    }
  }
};
}  // namespace

TEST_CASE("sim sensors: the laser's hold has the walls of the vehicle's hold") {
  Bench b(5, 5);
  const auto& h = b.sensors.hold();
  CHECK(h.x0 == 0.0);
  CHECK(h.x1 == 20.0);
  CHECK(h.y0 == 0.0);
  CHECK(h.y1 == 15.0);
  CHECK(h.ceiling == 12.0);
  CHECK_FALSE(h.frames.empty());
}

TEST_CASE("sim sensors: at rest on the floor the IMU reads +g on z, no rotation, attitude within its error") {
  Bench b(5, 5);
  double az = 0, ax = 0, gz = 0, roll = 0;
  int n = 0, attitude = 0;
  b.run(2000 * kMs, [&](hal::TimeNs) {
    msg::ImuSample s;
    while (b.rings->imu.try_pop(s)) {
      ax += s.acc_m_s2[0];
      az += s.acc_m_s2[2];
      gz += s.gyro_rad_s[2];
      ++n;
    }
    msg::AttitudeSample a;
    while (b.rings->attitude.try_pop(a)) {
      roll = std::max(roll, std::abs(a.roll_rad));
      CHECK(std::abs(a.yaw_rad - 0.3) < 0.3);
      ++attitude;
    }
  });
  REQUIRE(n > 190);  // 100 Hz for 2 s
  CHECK(attitude == n);
  CHECK(az / n == Approx(9.81).margin(0.06));  // + the accelerometer's bias
  CHECK(std::abs(ax / n) < 0.06);
  CHECK(std::abs(gz / n) < 0.002);
  CHECK(roll < 4 * 0.0175);  // about a degree of tilt error, as the real log's
}

TEST_CASE("sim sensors: near a bulkhead the scans see it, in the middle of the hold the URG's 5.6 m see nothing") {
  Bench wall(2.5, 2.5), middle(10.0, 7.5);
  wall.run(1000 * kMs, [](hal::TimeNs) {});
  middle.run(1000 * kMs, [](hal::TimeNs) {});
  const auto w = wall.sensors.stats(), m = middle.sensors.stats();
  CHECK(w.scans == 10);
  CHECK(m.scans == 10);
  CHECK(w.horizontal_return_fraction > 0.3);
  CHECK(w.scans_nearly_empty == 0);
  CHECK(m.horizontal_return_fraction < 0.05);
  CHECK(m.scans_nearly_empty == m.scans);
  // The mirror sectors see the floor in both places.
  CHECK(w.mirror_returns > 300);
  CHECK(m.mirror_returns > 300);
}

TEST_CASE("sim sensors: a scan arrives 60 ms after its middle beam, stamped at its start") {
  Bench b(2.5, 2.5);
  int scans = 0;
  b.run(1000 * kMs, [&](hal::TimeNs now) {
    msg::LaserScan s;
    while (b.rings->scans.try_pop(s)) {
      ++scans;
      const hal::TimeNs middle = s.stamp_ns + s.step_period_ns * (s.count / 2);
      CHECK(s.arrival_ns == middle + 60 * kMs);
      CHECK(now >= s.arrival_ns);
      CHECK(now < s.arrival_ns + 5 * kMs);
      CHECK(s.count == 769);
    }
  });
  CHECK(scans >= 9);
}

TEST_CASE("sim sensors: tracker fixes arrive 60-100 ms late and in order, and none while the tracker is lost") {
  Bench b(2.5, 2.5);
  int fixes = 0;
  hal::TimeNs last_t = -1;
  b.run(6000 * kMs, [&](hal::TimeNs now) {
    if (now == 3000 * kMs) b.sensors.set_tracker_lost(true);
    estimation::fusion::TrackerInput f;
    while (b.rings->tracker.try_pop(f)) {
      CHECK(now - f.t >= 60 * kMs);
      CHECK(now - f.t <= 105 * kMs);  // + the 5 ms step
      CHECK(f.t > last_t);
      CHECK((f.p - b.vehicle.truth().position).norm() < 0.05);
      CHECK(f.t <= 3000 * kMs);  // lost after the step at 3 s
      last_t = f.t;
      ++fixes;
    }
  });
  CHECK(fixes > 15);  // 10 Hz for 3 s, less lost packets and occlusions
  CHECK(b.sensors.stats().fixes_lost_by_fault > 0);
}

TEST_CASE("sim sensors: an unplugged laser sends no scan") {
  Bench b(2.5, 2.5);
  b.sensors.set_laser_unplugged(true);
  int scans = 0;
  b.run(1000 * kMs, [&](hal::TimeNs) {
    msg::LaserScan s;
    while (b.rings->scans.try_pop(s)) ++scans;
  });
  CHECK(scans == 0);
  CHECK(b.sensors.stats().scans_unplugged == 10);
}
