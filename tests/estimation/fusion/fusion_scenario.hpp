#pragma once
// A synthetic flight with every sensor the fusion takes, worked out from a
// known trajectory: the independent truth for the fusion and loop tests.
//
// The vehicle flies an ellipse (5 m x 3 m) in the 8 m x 5 m bay of
// tests/estimation/laser/synthetic_world.hpp at 1.5 m, with a slow yaw swing
// and a height wave. Its attitude is that of a quadrotor producing the
// trajectory's acceleration. Sensors, each with its own latency:
//   IMU 100 Hz (gyro and accelerometer with noise and offsets),
//   autopilot attitude 100 Hz (roll/pitch off by about 1 degree, like the
//   real log; yaw off by 3 degrees), baro 50 Hz (drifting offset),
//   ground-camera odometry 20 Hz (increments with noise), laser scans 10 Hz
//   (ray-cast, with the two mirror sectors seeing the floor),
//   optical tracker 10 Hz (5 mm, 80 ms late).
// Faults switch a source off or corrupt it over a time window.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "estimation/fusion/fusion_core.hpp"
#include "estimation/fusion/laser_front_end.hpp"
#include "tests/estimation/laser/synthetic_world.hpp"

namespace fusion_test {

using estimation::fusion::TimeNs;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kSec = 1'000'000'000;

struct Truth {
  Eigen::Vector3d p, v, a;
  double roll, pitch, yaw;
  Eigen::Matrix3d R;  // R_WB
};

inline double sec(TimeNs t) { return static_cast<double>(t) * 1e-9; }

inline Eigen::Matrix3d rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The trajectory, with the attitude that produces its acceleration.
inline Truth truth(TimeNs tn) {
  const double t = sec(tn);
  const double w = 2 * kPi / 30.0;  // one lap in 30 s
  const double wz = 2 * kPi / 17.0;
  Truth s{};
  s.p = {4.0 + 2.5 * std::sin(w * t), 2.5 - 1.5 * std::cos(w * t), 1.5 + 0.2 * std::sin(wz * t)};
  s.v = {2.5 * w * std::cos(w * t), 1.5 * w * std::sin(w * t), 0.2 * wz * std::cos(wz * t)};
  s.a = {-2.5 * w * w * std::sin(w * t), 1.5 * w * w * std::cos(w * t), -0.2 * wz * wz * std::sin(wz * t)};
  s.yaw = 0.6 * std::sin(2 * kPi * t / 23.0);
  const Eigen::Vector3d f = s.a + Eigen::Vector3d(0, 0, 9.81);
  const Eigen::Vector3d zh = Eigen::AngleAxisd(-s.yaw, Eigen::Vector3d::UnitZ()) * f.normalized();
  s.roll = -std::asin(zh.y());
  s.pitch = std::atan2(zh.x(), zh.z());
  s.R = rotation(s.roll, s.pitch, s.yaw);
  return s;
}

inline Eigen::Vector3d body_rate(TimeNs t) {
  const TimeNs h = kMs;
  const Eigen::Matrix3d R0 = truth(t - h).R, R1 = truth(t + h).R;
  const Eigen::Matrix3d dR = R0.transpose() * R1;  // rotation over 2h in the body frame
  const Eigen::AngleAxisd aa(dR);
  return aa.axis() * aa.angle() / (2.0 * sec(h));
}

struct Fault {
  enum Kind { none, camera_black, camera_textureless, camera_wrong, laser_unplugged, heights_vanish,
              tracker_outlier, tracker_off, imu_off, floor_raised } kind = none;
  TimeNs from = 0, to = 0;
  bool covers(TimeNs t) const { return kind != none && t >= from && t < to; }
};

struct Options {
  bool ground_camera = true, laser = true, tracker = true, baro = true;
  std::vector<Fault> faults;
  unsigned seed = 7;
  // Extra delivery delay on top of each stream's latency (for the late-sample tests).
  TimeNs camera_extra_delay = 0;
  // The ground camera's actual x-y error a frame (white); it reports 2 mm
  // whatever this is. Smaller: a camera whose reported covariance is
  // cautious, as the real odometer's is (docs/fusion.md, issue 17 part 4).
  double camera_sigma = 0.002;
  // Low plates lying on the floor (boxes from z = 0 to `height`): the mirror
  // rays that meet one read its top.
  struct Plate {
    double x0, x1, y0, y1, height;
  };
  std::vector<Plate> plates;
  // Inputs in the wrong convention: the accelerometer's z negated (gravity,
  // as the sFly logs write it), the gyro multiplied by this (-1: wrong sign).
  bool accel_z_negated = false;
  double gyro_factor = 1.0;
  // A downward rangefinder at 20 Hz reading this much more than the truth
  // (NaN: none).
  double rangefinder_offset = std::numeric_limits<double>::quiet_NaN();
  // Changes to the fusion's configuration (config() applies it last).
  std::function<void(estimation::fusion::FusionConfig&)> configure;
};

// Where the samples go: straight into a FusionCore, or (in the loop tests)
// into the drivers' rings.
struct Sink {
  virtual ~Sink() = default;
  virtual void attitude(const estimation::fusion::AttitudeInput&) = 0;
  virtual void imu(const estimation::fusion::ImuInput&) = 0;
  virtual void baro(const estimation::fusion::HeightInput&) = 0;
  virtual void scan(const estimation::fusion::ScanInput&) = 0;
  virtual void camera(const estimation::fusion::OdometryInput&) = 0;
  virtual void tracker(const estimation::fusion::TrackerInput&) = 0;
  virtual void rangefinder(const estimation::fusion::HeightInput&) {}
};

// The laser front end runs here synchronously as each scan arrives, with the
// latest attitude at or before the scan's time (as the laser worker does).
struct CoreSink final : Sink {
  explicit CoreSink(estimation::fusion::FusionCore& c)
      : core(c), laser(std::make_unique<estimation::fusion::LaserFrontEnd>(c.config())) {}
  estimation::fusion::FusionCore& core;
  std::unique_ptr<estimation::fusion::LaserFrontEnd> laser;
  std::vector<estimation::fusion::AttitudeInput> attitudes;
  void attitude(const estimation::fusion::AttitudeInput& in) override {
    attitudes.push_back(in);
    core.push_attitude(in);
  }
  void imu(const estimation::fusion::ImuInput& in) override { core.push_imu(in); }
  void baro(const estimation::fusion::HeightInput& in) override { core.push_baro(in); }
  void scan(const estimation::fusion::ScanInput& in) override {
    estimation::fusion::AttitudeInput a{};
    for (auto it = attitudes.rbegin(); it != attitudes.rend(); ++it) {
      if (it->t <= in.t) {
        a = *it;
        break;
      }
    }
    const estimation::fusion::LaserOutputs& o = laser->process(in, a.roll, a.pitch);
    if (o.has_height) core.push_mirror_height(o.height);
    if (o.has_odometry) core.push_laser(o.odometry);
  }
  void camera(const estimation::fusion::OdometryInput& in) override { core.push_ground_camera(in); }
  void tracker(const estimation::fusion::TrackerInput& in) override { core.push_tracker(in); }
  void rangefinder(const estimation::fusion::HeightInput& in) override { core.push_rangefinder(in); }
};

// One sample as it reaches the fusion: when it arrives, and what it is.
struct Delivery {
  TimeNs arrival;
  int order;  // tie-break for equal arrivals: generation order
  std::function<void(Sink&)> push;
};

inline const Fault* active_fault(const Options& o, Fault::Kind k, TimeNs t) {
  for (const Fault& f : o.faults)
    if (f.kind == k && f.covers(t)) return &f;
  return nullptr;
}

// Mirror sectors as in tests/estimation/laser/mirror_height_test.cpp.
inline estimation::laser::MirrorHeightConfig mirror_config() {
  estimation::laser::MirrorHeightConfig c;
  c.sector[0] = {0, 40, Eigen::Vector3d(0.10, 0.05, 0.0), Eigen::Vector3d(0.1, 0.0, -1.0).normalized(), 0.03};
  c.sector[1] = {728, 768, Eigen::Vector3d(-0.10, 0.05, 0.0), Eigen::Vector3d(-0.1, 0.0, -1.0).normalized(), 0.03};
  return c;
}

inline estimation::fusion::FusionConfig config(const Options& o) {
  using estimation::fusion::Source;
  estimation::fusion::FusionConfig c;
  c.mirror_heights = true;
  c.ground_camera_per_metre = 0.0;  // this camera's increments have exactly the noise they report
  c.mirror = mirror_config();
  c.laser_odometer.first_beam = 44;
  c.laser_odometer.last_beam = 725;
  c.enabled[static_cast<int>(Source::ground_camera)] = o.ground_camera;
  c.enabled[static_cast<int>(Source::laser)] = o.laser;
  c.enabled[static_cast<int>(Source::tracker)] = o.tracker;
  c.enabled[static_cast<int>(Source::baro)] = o.baro;
  c.enabled[static_cast<int>(Source::rangefinder)] = !std::isnan(o.rangefinder_offset);
  if (o.configure) o.configure(c);
  return c;
}

// Every sample of the flight from `from` to `duration`, sorted by arrival
// (a later `from` continues the flight: the benchmarks fly it in chunks).
inline std::vector<Delivery> deliveries(const Options& o, TimeNs duration, TimeNs from = 0) {
  using namespace estimation::fusion;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto n = [&](double s) { return s * n01(rng); };
  std::vector<Delivery> d;
  int order = 0;
  auto add = [&](TimeNs arrival, std::function<void(Sink&)> f) { d.push_back({arrival, order++, std::move(f)}); };

  const Eigen::Vector3d gyro_bias(0.002, -0.003, 0.001), accel_bias(0.05, -0.04, 0.03);
  const double roll_err = 1.0 * kDeg, pitch_err = -0.8 * kDeg, yaw_err = 3.0 * kDeg;
  const auto world = laser_test::room(8.0, 5.0);
  const auto mirror = mirror_config();
  double baro_bias = 0.4;
  TimeNs prev_cam = -1;

  for (TimeNs t = from; t <= duration; t += 10 * kMs) {
    const Truth s = truth(t);
    if (!active_fault(o, Fault::imu_off, t)) {
      ImuInput imu;
      imu.t = t;
      imu.gyro = body_rate(t) + gyro_bias + Eigen::Vector3d(n(0.003), n(0.003), n(0.003));
      imu.accel = s.R.transpose() * (s.a + Eigen::Vector3d(0, 0, 9.81)) + accel_bias +
                  Eigen::Vector3d(n(0.05), n(0.05), n(0.05));
      if (o.accel_z_negated) imu.accel.z() = -imu.accel.z();
      imu.gyro *= o.gyro_factor;
      add(t + 2 * kMs, [imu](Sink& c) { c.imu(imu); });
    }
    AttitudeInput att{t, s.roll + roll_err + n(0.002), s.pitch + pitch_err + n(0.002), s.yaw + yaw_err};
    add(t + 2 * kMs, [att](Sink& c) { c.attitude(att); });

    if (t % (20 * kMs) == 0 && o.baro) {
      baro_bias += n(0.002);
      HeightInput b{t, s.p.z() + baro_bias + n(0.03), true, 0};
      add(t + 3 * kMs, [b](Sink& c) { c.baro(b); });
    }

    if (t % (50 * kMs) == 0) {  // ground camera, 20 Hz
      OdometryInput vo;
      vo.t = t;
      const Fault* black = active_fault(o, Fault::camera_black, t);
      const Fault* flat = active_fault(o, Fault::camera_textureless, t);
      if (black || flat) {
        vo.valid = false;
        vo.detail = black ? 3 : 4;  // the odometer's image_too_dark / textureless codes
      } else if (prev_cam < 0) {
        vo.restart = true;
      } else {
        const Truth p = truth(prev_cam);
        const Eigen::Vector2d dw = (s.p - p.p).head<2>();
        const double c = std::cos(p.yaw), sn = std::sin(p.yaw);
        vo.valid = true;
        vo.t_prev = prev_cam;
        vo.dx = c * dw.x() + sn * dw.y() + n(o.camera_sigma);
        vo.dy = -sn * dw.x() + c * dw.y() + n(o.camera_sigma);
        vo.dyaw = std::remainder(s.yaw - p.yaw, 2 * kPi) + n(0.001);
        if (active_fault(o, Fault::camera_wrong, t)) {  // "valid" but wrong: a drifting odometer
          vo.dx = 1.8 * vo.dx + 0.03;
          vo.dy = 1.8 * vo.dy - 0.02;
        }
        vo.covariance = Eigen::Vector3d(0.002 * 0.002, 0.002 * 0.002, 0.001 * 0.001).asDiagonal();
      }
      prev_cam = t;
      add(t + 30 * kMs + o.camera_extra_delay, [vo](Sink& c) { c.camera(vo); });
    }

    if (t % (100 * kMs) == 0 && !active_fault(o, Fault::laser_unplugged, t)) {  // laser, 10 Hz
      ScanInput scan;
      scan.t = t;
      const laser_test::UrgModel m;
      scan.count = m.beams;
      scan.angle_min = m.angle_min;
      scan.angle_increment = m.angle_increment;
      const std::vector<float> r = laser_test::scan(world, s.p.x(), s.p.y(), s.yaw, 0.01, static_cast<unsigned>(rng()));
      for (int i = 0; i < m.beams; ++i) scan.ranges[static_cast<std::size_t>(i)] = r[static_cast<std::size_t>(i)];
      const Eigen::Matrix3d tilt = rotation(s.roll, s.pitch, 0.0);
      const bool heights = !active_fault(o, Fault::heights_vanish, t);
      // A 0.4 m high tank top under the vehicle (the walls are unchanged).
      const double floor_z = active_fault(o, Fault::floor_raised, t) ? 0.4 : 0.0;
      for (int k = 0; k < 2; ++k) {
        const auto& sec_k = mirror.sector[k];
        const Eigen::Vector3d og = tilt * sec_k.origin_B, dg = tilt * sec_k.direction_B;
        double along = (floor_z - s.p.z() - og.z()) / dg.z();
        const Eigen::Vector3d hit = s.p + og + along * dg;
        for (const Options::Plate& pl : o.plates)
          if (hit.x() >= pl.x0 && hit.x() <= pl.x1 && hit.y() >= pl.y0 && hit.y() <= pl.y1)
            along = (floor_z + pl.height - s.p.z() - og.z()) / dg.z();
        for (int i = sec_k.first_beam; i <= sec_k.last_beam; ++i)
          scan.ranges[static_cast<std::size_t>(i)] =
              heights ? static_cast<float>(along + sec_k.range_offset + n(0.01)) : 0.0f;
      }
      add(t + 110 * kMs, [scan](Sink& c) { c.scan(scan); });
    }

    if (t % (50 * kMs) == 0 && !std::isnan(o.rangefinder_offset)) {  // rangefinder, 20 Hz, along the body's -z
      const HeightInput r{t, (s.p.z() + o.rangefinder_offset) / (std::cos(s.roll) * std::cos(s.pitch)) + n(0.005),
                          true, 0};
      add(t + 5 * kMs, [r](Sink& c) { c.rangefinder(r); });
    }

    if (t % (100 * kMs) == 0 && !active_fault(o, Fault::tracker_off, t)) {  // tracker, 10 Hz
      TrackerInput fix{t, s.p + Eigen::Vector3d(n(0.005), n(0.005), n(0.005)), 0.005};
      if (active_fault(o, Fault::tracker_outlier, t)) fix.p += Eigen::Vector3d(2.0, -1.0, 0.5);
      add(t + 80 * kMs, [fix](Sink& c) { c.tracker(fix); });
    }
  }
  std::stable_sort(d.begin(), d.end(), [](const Delivery& a, const Delivery& b) {
    return a.arrival != b.arrival ? a.arrival < b.arrival : a.order < b.order;
  });
  return d;
}

// What one tick of the run published, next to the truth at its time.
struct Record {
  TimeNs now;
  estimation::fusion::FusedEstimate est;
  Truth truth;
};

// Runs the fusion as the loop would at 100 Hz: push what has arrived, step.
inline std::vector<Record> run(const Options& o, TimeNs duration, bool start_at_truth = true) {
  using namespace estimation::fusion;
  FusionCore core(config(o));
  if (start_at_truth) {
    const Truth s0 = truth(0);
    core.initialise(0, s0.p, s0.yaw, s0.v);
  }
  const std::vector<Delivery> d = deliveries(o, duration);
  std::vector<Record> out;
  CoreSink sink(core);
  std::size_t next = 0;
  for (TimeNs now = 10 * kMs; now <= duration; now += 10 * kMs) {
    while (next < d.size() && d[next].arrival <= now) d[next++].push(sink);
    out.push_back({now, core.step(now), truth(now)});
  }
  return out;
}

inline double horizontal_error(const Record& r) { return (r.est.position - r.truth.p).head<2>().norm(); }

inline double max_horizontal_error(const std::vector<Record>& rs, TimeNs from, TimeNs to) {
  double m = 0;
  for (const Record& r : rs)
    if (r.now >= from && r.now < to) m = std::max(m, horizontal_error(r));
  return m;
}

inline double max_height_error(const std::vector<Record>& rs, TimeNs from, TimeNs to) {
  double m = 0;
  for (const Record& r : rs)
    if (r.now >= from && r.now < to) m = std::max(m, std::abs(r.est.position.z() - r.truth.p.z()));
  return m;
}

// The largest tick-to-tick move of the estimate beyond the truth's own move:
// a jump in the output.
inline double max_jump(const std::vector<Record>& rs, TimeNs from, TimeNs to) {
  double m = 0;
  for (std::size_t i = 1; i < rs.size(); ++i) {
    if (rs[i].now < from || rs[i].now >= to) continue;
    const Eigen::Vector3d de = rs[i].est.position - rs[i - 1].est.position;
    const Eigen::Vector3d dt = rs[i].truth.p - rs[i - 1].truth.p;
    m = std::max(m, (de - dt).norm());
  }
  return m;
}

}  // namespace fusion_test
