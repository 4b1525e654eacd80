// The simulated world under the real drivers: each device's data reaches its
// driver over the wire protocol and matches the truth; the AscTec's commands
// fly the vehicle; every fault of issue 11's table shows on the driver side;
// a run is the same bytes for the same seed.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "sim_world_rig.hpp"

using namespace sim_world_test;
namespace urg = drivers::urg;
namespace asc = drivers::asctec;

TEST_CASE("the real URG driver receives 10 Hz scans whose ranges are the ray-cast at the truth pose") {
  Rig rig(bare_hold_config(), {.urg = true, .asctec = false});
  std::vector<msg::LaserScan> got;
  int compared = 0, within = 0;
  double forward = 0.0;
  rig.run_for(10 * kNsPerS, [&](TimeNs) {
    msg::LaserScan s;
    while (rig.scans.try_pop(s)) {
      got.push_back(s);
      // The vehicle sits still: the truth pose now is the pose of the scan.
      const Eigen::Isometry3d T_WB = rig.world.body_pose();
      for (int i = 0; i < s.count; ++i) {
        const std::size_t k = static_cast<std::size_t>(i);
        if (!std::isfinite(s.range_m[k])) continue;
        const int step = s.first_step + i;
        const double exact = rig.world.scanner().exact_range(rig.world.hold(), T_WB, step);
        ++compared;
        if (std::abs(static_cast<double>(s.range_m[k]) - exact) < 0.05 + 0.03 * exact) ++within;
        if (step == 384) forward = static_cast<double>(s.range_m[k]);
      }
    }
  });
  const urg::UrgStatus st = rig.urg->status();
  CHECK(st.state == urg::UrgState::streaming);
  // 10 s at 10 Hz, less the handshake.
  REQUIRE(got.size() >= 95);
  CHECK(got.size() <= 101);
  for (std::size_t i = 1; i < got.size(); ++i) {
    CHECK(std::abs(static_cast<double>(got[i].stamp_ns - got[i - 1].stamp_ns) - 100e6) < 2e6);
  }
  CHECK(compared > 300 * static_cast<int>(got.size()));
  CHECK(within > 0.99 * compared);
  // Straight ahead: the x = 0 wall, 2 m from the body origin (the scanner sits on it).
  CHECK(forward == Approx(2.0).margin(0.06));
}

TEST_CASE("the real AscTec link reports the truth's attitude, IMU and height within the models' noise") {
  Rig rig(bare_hold_config(), {.urg = false, .asctec = true});
  std::vector<msg::AttitudeSample> att;
  std::vector<msg::ImuSample> imus;
  rig.run_for(3 * kNsPerS, [&](TimeNs) {
    for (const auto& a : drain(rig.attitude)) att.push_back(a);
    for (const auto& m : drain(rig.imu)) imus.push_back(m);
  });
  REQUIRE(att.size() > 100);  // 50 Hz polls
  REQUIRE(imus.size() > 100);
  const hal::sim::TruthState& s = rig.world.vehicle().truth();
  for (const auto& a : att) {
    CHECK(std::abs(a.roll_rad - s.roll) < 0.08);  // 1 degree OU, 4 sigma
    CHECK(std::abs(a.pitch_rad - s.pitch) < 0.08);
    CHECK(std::abs(std::remainder(a.yaw_rad - s.yaw, 2 * M_PI)) < 0.25);  // compass 0.05 rad OU
  }
  double az = 0;
  for (const auto& m : imus) {
    az += m.acc_m_s2[2];
    CHECK(std::abs(m.acc_m_s2[0]) < 0.3);
    CHECK(std::abs(m.gyro_rad_s[2]) < 0.03);
  }
  CHECK(az / static_cast<double>(imus.size()) == Approx(9.81).margin(0.1));
  const auto flights = drain(rig.flight);
  REQUIRE(!flights.empty());
  CHECK_FALSE(flights.back().motors_on);  // on the floor, motors not started
  CHECK(rig.asctec->status().serial_enabled);
}

TEST_CASE("CTRL_INPUT through the real link starts the motors by the sticks and lifts the vehicle off") {
  Rig rig(bare_hold_config(), {.urg = false, .asctec = true});
  rig.run_for(500 * kNsPerMs);
  auto heights0 = drain(rig.height);
  REQUIRE(!heights0.empty());
  const double h0 = heights0.back().height_m;
  // Thrust alone does not start the motors.
  asc::AttitudeCommand thrust_only;
  thrust_only.thrust = 0.8;
  rig.command_for(500 * kNsPerMs, thrust_only);
  CHECK_FALSE(rig.world.vehicle().truth().motors_on);
  // Every command the link sent on the clean wire was accepted and handed on.
  CHECK(rig.world.counters().commands > 5);
  // (the last one sent may still be on the wire: 17 bytes at 57600 baud are 3 ms)
  CHECK(rig.world.counters().commands <= rig.asctec->status().commands_sent);
  CHECK(rig.world.counters().commands + 1 >= rig.asctec->status().commands_sent);

  rig.take_off(1.5, 4 * kNsPerS);
  const hal::sim::TruthState& s = rig.world.vehicle().truth();
  CHECK(s.motors_on);
  CHECK_FALSE(s.on_ground);
  CHECK(s.position.z() > 1.0);
  drain(rig.flight);
  rig.command_for(700 * kNsPerMs, [&] {  // LL_STATUS comes with every 20th poll: twice a second
    asc::AttitudeCommand c;
    c.thrust = rig.world.vehicle().hover_fraction();
    return c;
  }());
  const auto flights = drain(rig.flight);
  REQUIRE(!flights.empty());
  CHECK(flights.back().motors_on);  // LL_STATUS from the vehicle's truth
  CHECK(flights.back().flying);
  const auto heights = drain(rig.height);
  REQUIRE(!heights.empty());
  // Pressure height: arbitrary zero, 3 cm noise, slow drift.
  CHECK(heights.back().height_m - h0 == Approx(s.position.z()).margin(0.25));
  CHECK(rig.world.asctec().commands_accepted() == rig.world.counters().commands);
}

TEST_CASE("the link's emergency stop stops the vehicle's motors and LL_STATUS reports them off") {
  Rig rig(bare_hold_config(), {.urg = false, .asctec = true});
  rig.take_off(1.0, 3 * kNsPerS);
  REQUIRE(rig.world.vehicle().truth().motors_on);
  rig.asctec->emergency_stop();
  rig.run_for(200 * kNsPerMs);
  CHECK(rig.world.asctec().emergency_stops() >= 1);
  CHECK_FALSE(rig.world.vehicle().truth().motors_on);
  drain(rig.flight);
  rig.run_for(300 * kNsPerMs);
  const auto flights = drain(rig.flight);
  REQUIRE(!flights.empty());
  CHECK_FALSE(flights.back().motors_on);
}

TEST_CASE("the real V4L2 backend and UeyeCamera receive 20 Hz frames whose content follows the pose") {
  Rig rig(bare_hold_config(), {.urg = false, .asctec = true, .camera = true});
  rig.take_off(1.0, 3 * kNsPerS);
  // On the floor the camera was under it (black): let the exposure control settle.
  rig.hover_for(3 * kNsPerS, [&](TimeNs) {
    while (rig.camera->take_frame()) {
    }
  });
  std::vector<std::vector<std::uint8_t>> frames;
  std::vector<TimeNs> times;
  std::vector<float> brightness;
  rig.hover_for(2 * kNsPerS, [&](TimeNs) {
    while (auto f = rig.camera->take_frame()) {
      const drivers::ueye::FrameView& v = f->view();
      REQUIRE(v.width == 752);
      REQUIRE(v.height == 480);
      std::vector<std::uint8_t> img(static_cast<std::size_t>(v.width) * v.height);
      for (std::uint32_t r = 0; r < v.height; ++r) std::memcpy(img.data() + r * v.width, v.data + r * v.stride, v.width);
      frames.push_back(std::move(img));
      times.push_back(v.time);
      brightness.push_back(v.mean_brightness);
    }
  }, 0.1, 1 * kNsPerS);  // hover, then drift sideways
  REQUIRE(frames.size() >= 38);  // 2 s at 20 Hz
  CHECK(frames.size() <= 41);
  for (std::size_t i = 1; i < times.size(); ++i) CHECK(times[i] - times[i - 1] == 50 * kNsPerMs);
  CHECK(brightness.back() > 40.0f);  // the floor is seen, exposed, not saturated
  CHECK(brightness.back() < 215.0f);
  // Consecutive frames differ (the pose and the noise), and a far one much more than the noise.
  auto mean_abs_diff = [](const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
    double d = 0;
    for (std::size_t i = 0; i < a.size(); ++i) d += std::abs(int(a[i]) - int(b[i]));
    return d / static_cast<double>(a.size());
  };
  CHECK(mean_abs_diff(frames[0], frames[1]) > 0.5);
  CHECK(mean_abs_diff(frames.front(), frames.back()) > 4.0 * mean_abs_diff(frames[0], frames[1]));
  CHECK(rig.world.counters().frames_rendered >= frames.size());
}

TEST_CASE("the DroneCAN node receives the vehicle's battery and the range to the floor") {
  Rig rig(bare_hold_config(), {.urg = false, .asctec = true, .can = true});
  rig.take_off(1.2, 3 * kNsPerS);
  drain(rig.node->battery_samples());
  drain(rig.node->range_samples());
  rig.command_for(1 * kNsPerS, [&] {
    asc::AttitudeCommand c;
    c.thrust = rig.world.vehicle().hover_fraction();
    return c;
  }());
  const auto b = drain(rig.node->battery_samples());
  const auto r = drain(rig.node->range_samples());
  REQUIRE(b.size() >= 8);   // 10 Hz
  REQUIRE(r.size() >= 18);  // 20 Hz
  CHECK(b.back().voltage == Approx(rig.world.vehicle().battery_voltage()).margin(0.05));
  CHECK(b.back().current > 5.0f);  // the motors draw
  CHECK(b.back().state_of_charge_pct >= 95);
  REQUIRE(r.back().valid());
  const hal::sim::TruthState& s = rig.world.vehicle().truth();
  CHECK(r.back().range == Approx(s.position.z() / (std::cos(s.roll) * std::cos(s.pitch))).margin(0.05));
}

TEST_CASE("the tracker's fixes arrive late, near the truth, and stop while the tracker is lost") {
  auto cfg = bare_hold_config();
  cfg.faults.push_back({world::FaultKind::tracker_lost, 5.0, 3.0});
  Rig rig(cfg, {.urg = false, .asctec = false});
  std::vector<hal::sim::TrackerFix> fixes;
  rig.run_for(12 * kNsPerS, [&](TimeNs now) {
    hal::sim::TrackerFix f;
    while (rig.world.pop_tracker_fix(f)) {
      CHECK(f.arrival <= now);
      CHECK(now - f.t >= 60 * kNsPerMs);
      CHECK((f.position - rig.world.vehicle().truth().position).norm() < 0.03);
      fixes.push_back(f);
    }
  });
  int before = 0, during = 0, after = 0;
  for (const auto& f : fixes) {
    const double t = hal::to_seconds(f.t);
    (t < 5.0 ? before : t < 8.0 ? during : after) += 1;
  }
  CHECK(before > 35);
  CHECK(during == 0);
  CHECK(after > 30);
  CHECK(rig.world.tracker().counts().lost_by_fault > 20);
}

TEST_CASE("laser unplugged: the URG driver sees the device gone, then reconnects and streams again") {
  auto cfg = bare_hold_config();
  cfg.faults.push_back({world::FaultKind::laser_unplugged, 3.0, 2.0});
  Rig rig(cfg, {.urg = true, .asctec = false});
  std::vector<TimeNs> stamps;
  rig.run_for(9 * kNsPerS, [&](TimeNs) {
    for (const auto& s : drain(rig.scans)) stamps.push_back(s.stamp_ns);
  });
  const urg::UrgStatus st = rig.urg->status();
  CHECK(st.fault(urg::UrgFault::disconnected) >= 1);
  CHECK(st.connects >= 2);
  CHECK(st.state == urg::UrgState::streaming);
  int gap = 0, after = 0;
  for (TimeNs t : stamps) {
    if (t > 3100 * kNsPerMs && t < 5000 * kNsPerMs) ++gap;
    if (t > 6 * kNsPerS) ++after;
  }
  CHECK(gap == 0);
  CHECK(after >= 25);
}

TEST_CASE("the autopilot link corrupting 10 % of its frames for 5 s shows as the link's CRC errors") {
  auto cfg = bare_hold_config();
  cfg.faults.push_back({world::FaultKind::autopilot_corrupt, 2.0, 5.0, 0.1});
  Rig rig(cfg, {.urg = false, .asctec = true});
  rig.run_for(2 * kNsPerS);
  const auto crc0 = rig.asctec->status().codec_error(asc::AsctecError::bad_crc);
  CHECK(crc0 == 0);
  const auto frames0 = rig.asctec->status().frames;
  rig.run_for(5 * kNsPerS);
  const auto st = rig.asctec->status();
  const double bad = st.codec_error(asc::AsctecError::bad_crc);
  const double good = static_cast<double>(st.frames - frames0);
  CHECK(bad / (bad + good) == Approx(0.1).margin(0.04));
  for (std::size_t e = 0; e < asc::kAsctecErrorCount; ++e)
    INFO(asc::to_string(static_cast<asc::AsctecError>(e)) << " " << st.codec_errors[e]);
  const std::uint64_t corrupted = rig.world.asctec().frames_corrupted();
  CHECK(corrupted >= static_cast<std::uint64_t>(bad));  // the last ones may be on the wire
  rig.run_for(2 * kNsPerS);
  // Over: no more corrupted, and the link counted each one.
  CHECK(rig.world.asctec().frames_corrupted() == corrupted);
  CHECK(rig.asctec->status().codec_error(asc::AsctecError::bad_crc) == corrupted);
  CHECK(rig.asctec->status().state == asc::AsctecLinkState::alive);
}

TEST_CASE("battery low: LL_STATUS and the DroneCAN monitor report the drained battery") {
  auto cfg = bare_hold_config();
  cfg.faults.push_back({world::FaultKind::battery_low, 1.0, 0.0, 0.05});
  Rig rig(cfg, {.urg = false, .asctec = true, .can = true});
  rig.run_for(900 * kNsPerMs);
  const auto b0 = drain(rig.battery);
  REQUIRE(!b0.empty());
  rig.run_for(1 * kNsPerS);
  const auto b1 = drain(rig.battery);
  const auto c1 = drain(rig.node->battery_samples());
  REQUIRE(!b1.empty());
  REQUIRE(!c1.empty());
  CHECK(b1.back().voltage_v < b0.back().voltage_v - 1.0);
  CHECK(c1.back().state_of_charge_pct == 5);
  CHECK(c1.back().voltage == Approx(b1.back().voltage_v).margin(0.01));
}

TEST_CASE("the pilot's serial switch off: the link reports it and the ARM7 ignores the commands") {
  auto cfg = bare_hold_config();
  cfg.faults.push_back({world::FaultKind::serial_switch_off, 1.0, 2.0});
  Rig rig(cfg, {.urg = false, .asctec = true});
  rig.run_for(1500 * kNsPerMs);
  CHECK_FALSE(rig.asctec->status().serial_enabled);
  CHECK(rig.asctec->status().fault(asc::AsctecFault::serial_disabled) == 1);
  const auto accepted = rig.world.counters().commands;
  asc::AttitudeCommand c;
  rig.command_for(1 * kNsPerS, c);
  CHECK(rig.world.counters().commands == accepted);
  CHECK(rig.world.asctec().commands_ignored() > 0);
  rig.run_for(800 * kNsPerMs);
  CHECK(rig.asctec->status().serial_enabled);
  rig.command_for(500 * kNsPerMs, c);
  CHECK(rig.world.counters().commands > accepted);
}

TEST_CASE("camera black and textureless floor: the camera driver's frames go black, then flat") {
  auto cfg = bare_hold_config();
  cfg.faults.push_back({world::FaultKind::camera_black, 7.5, 0.5});
  cfg.faults.push_back({world::FaultKind::floor_textureless, 8.5, 0.0});
  Rig rig(cfg, {.urg = false, .asctec = true, .camera = true});
  rig.take_off(1.0, 3 * kNsPerS);
  struct Seen {
    TimeNs t;
    float mean;
    double spread;
  };
  std::vector<Seen> seen;
  rig.hover_for(3 * kNsPerS, [&](TimeNs) {
    while (rig.camera->take_frame()) {
    }
  });
  rig.hover_for(3 * kNsPerS, [&](TimeNs) {
    while (auto f = rig.camera->take_frame()) {
      const drivers::ueye::FrameView& v = f->view();
      // Texture, not noise or vignetting: the spread of 16 x 16 block means in the centre.
      double sum = 0, sum2 = 0;
      int blocks = 0;
      for (std::uint32_t by = v.height / 2 - 128; by < v.height / 2 + 128; by += 16) {
        for (std::uint32_t bx = v.width / 2 - 128; bx < v.width / 2 + 128; bx += 16) {
          double m = 0;
          for (std::uint32_t y = by; y < by + 16; ++y)
            for (std::uint32_t x = bx; x < bx + 16; ++x) m += v.data[y * v.stride + x];
          m /= 256.0;
          sum += m;
          sum2 += m * m;
          ++blocks;
        }
      }
      const double d = std::sqrt(std::max(0.0, sum2 / blocks - (sum / blocks) * (sum / blocks)));
      seen.push_back({v.time, v.mean_brightness, d});
    }
  });
  double textured = 0, flat = 0;
  int nt = 0, nf = 0, black = 0, in_black = 0;
  for (const Seen& s : seen) {
    const double t = hal::to_seconds(s.t);
    if (t < 7.45) {
      textured += s.spread;
      ++nt;
    } else if (t > 7.55 && t < 7.95) {
      ++in_black;
      black += s.mean == 0.0f ? 1 : 0;
    } else if (t > 8.55) {
      flat += s.spread;
      ++nf;
    }
  }
  REQUIRE(nt > 0);
  REQUIRE(nf > 0);
  REQUIRE(in_black > 0);
  CHECK(black == in_black);
  // The flat floor leaves the vignetting's slow gradient; the texture's blobs spread the blocks.
  CHECK(flat / nf < 2.0);
  CHECK(textured / nt > 4.0 * (flat / nf));
}

namespace {
struct Recorded {
  std::vector<msg::LaserScan> scans;
  std::vector<msg::AttitudeSample> att;
  std::vector<msg::ImuSample> imu;
  std::vector<msg::HeightSample> height;
};

Recorded fly_ten_seconds(std::uint64_t seed) {
  auto cfg = world_config();
  cfg.seed = seed;
  cfg.wind = true;
  cfg.vehicle.disturbance.turbulence_sigma = 0.3;
  Rig rig(cfg, {.urg = true, .asctec = true});
  Recorded r;
  auto collect = [&](TimeNs) {
    for (const auto& s : drain(rig.scans)) r.scans.push_back(s);
    for (const auto& a : drain(rig.attitude)) r.att.push_back(a);
    for (const auto& m : drain(rig.imu)) r.imu.push_back(m);
    for (const auto& h : drain(rig.height)) r.height.push_back(h);
  };
  rig.run_for(1 * kNsPerS, collect);
  rig.take_off(1.0, 8 * kNsPerS);
  rig.run_for(1 * kNsPerS, collect);
  collect(0);
  return r;
}
}  // namespace

TEST_CASE("same seed, same config: the drivers receive the same samples bit for bit") {
  const Recorded a = fly_ten_seconds(3), b = fly_ten_seconds(3);
  REQUIRE(a.scans.size() > 20);
  REQUIRE(a.scans.size() == b.scans.size());
  for (std::size_t i = 0; i < a.scans.size(); ++i) {
    CHECK(a.scans[i].stamp_ns == b.scans[i].stamp_ns);
    CHECK(std::memcmp(a.scans[i].raw.data(), b.scans[i].raw.data(), sizeof a.scans[i].raw) == 0);
  }
  REQUIRE(a.att.size() == b.att.size());
  REQUIRE(a.imu.size() == b.imu.size());
  REQUIRE(a.height.size() == b.height.size());
  CHECK(std::memcmp(a.att.data(), b.att.data(), a.att.size() * sizeof a.att[0]) == 0);
  CHECK(std::memcmp(a.imu.data(), b.imu.data(), a.imu.size() * sizeof a.imu[0]) == 0);
  CHECK(std::memcmp(a.height.data(), b.height.data(), a.height.size() * sizeof a.height[0]) == 0);
  // And another seed is another world.
  const Recorded c = fly_ten_seconds(4);
  REQUIRE(!c.att.empty());
  CHECK(std::memcmp(a.att.data(), c.att.data(), std::min(a.att.size(), c.att.size()) * sizeof a.att[0]) != 0);
}

TEST_CASE("wind on a vehicle without its own wind blows the hold's standard wind, off is calm") {
  hal::VirtualClock c1(0), c2(0), c3(0);
  auto cfg = world_config();
  cfg.wind = true;
  world::SimWorld windy(cfg, c1);
  const auto& d = windy.vehicle().config().disturbance;
  CHECK(d.mean_wind.isApprox(world::standard_hold_wind().mean_wind));
  CHECK(d.mean_wind.norm() > 0.5);
  CHECK(d.turbulence_sigma > 0);
  CHECK(d.gust_count == 2);
  // A vehicle with its own wind keeps it.
  cfg.vehicle.disturbance.turbulence_sigma = 0.3;
  world::SimWorld own(cfg, c2);
  CHECK(own.vehicle().config().disturbance.turbulence_sigma == 0.3);
  CHECK(own.vehicle().config().disturbance.mean_wind.isZero());
  cfg.wind = false;
  world::SimWorld calm(cfg, c3);
  CHECK(calm.vehicle().config().disturbance.turbulence_sigma == 0);
  CHECK(calm.vehicle().config().disturbance.gust_count == 0);
}
