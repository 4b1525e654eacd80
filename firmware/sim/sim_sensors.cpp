#include "firmware/sim/sim_sensors.hpp"
#include "firmware/vehicle_description.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "hal/kit/angles.hpp"
#include "hal/kit/random.hpp"

namespace firmware::sim {

namespace ef = estimation::fusion;
using hal::TimeNs;

namespace {

Eigen::Matrix3d rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

hal::sim::laser::CargoHold hold_for(const SimSensorsConfig& cfg, const hal::sim::HoldParams& box,
                                    const std::vector<Eigen::Vector3d>& path, std::uint64_t seed) {
  hal::sim::laser::HoldSpec spec = cfg.hold;
  spec.seed = hal::kit::stream_seed(seed, 11);
  return hal::sim::laser::make_hold_in_box(spec, box.min, box.max, path);
}
}  // namespace

ef::FusionConfig fusion_config_for(const SimSensorsConfig& sensors) {
  ef::FusionConfig c;
  const auto idx = [](ef::Source s) { return static_cast<std::size_t>(s); };
  const hal::replay::LaserCalibration& l = sensors.urg.calibration;
  c.enabled[idx(ef::Source::ground_camera)] = false;
  c.enabled[idx(ef::Source::rangefinder)] = false;
  c.enabled[idx(ef::Source::laser)] = sensors.laser;
  c.enabled[idx(ef::Source::mirror_height)] = sensors.laser && l.mirror_count > 0;
  c.enabled[idx(ef::Source::baro)] = sensors.baro;
  c.enabled[idx(ef::Source::tracker)] = sensors.tracker;
  firmware::apply_laser_calibration(l, c);
  return c;
}

template <typename T, std::size_t N>
bool SimulatedSensors::DelayLine<T, N>::push(const T& v, TimeNs at) {
  if (count == N) return false;
  const std::size_t i = (head + count) % N;
  item[i] = v;
  arrival[i] = at;
  ++count;
  return true;
}

template <typename T, std::size_t N>
template <typename F>
void SimulatedSensors::DelayLine<T, N>::deliver(TimeNs now, F&& f) {
  while (count > 0 && arrival[head] <= now) {
    f(item[head]);
    head = (head + 1) % N;
    --count;
  }
}

SimulatedSensors::SimulatedSensors(const SimSensorsConfig& config, const hal::sim::HoldParams& hold,
                                   const std::vector<Eigen::Vector3d>& path, std::uint64_t seed)
    : cfg_(config),
      hold_(hold_for(config, hold, path, seed)),
      scanner_([&] {
        hal::sim::laser::ScannerModel m = config.urg;
        m.noise = config.scanner;
        return m;
      }()),
      autopilot_(config.autopilot, hal::kit::stream_seed(seed, 21)),
      baro_model_(config.baro_spec, hal::kit::stream_seed(seed, 22)),
      tracker_model_(config.tracker_spec, hal::kit::stream_seed(seed, 23)),
      scan_seed_(hal::kit::stream_seed(seed, 24)),
      imu_period_(hal::period_from_hz(config.imu_hz)),
      baro_period_(hal::period_from_hz(config.baro_spec.rate_hz)),
      scan_period_(hal::period_from_hz(scanner_.model().calibration.rate_hz)),
      tracker_period_(hal::period_from_hz(config.tracker_spec.rate_hz)),
      next_scan_(config.scan_phase),
      scan_q_(std::make_unique<DelayLine<msg::LaserScan, 4>>()),
      scan_buffer_(std::make_unique<msg::LaserScan>()) {}

void SimulatedSensors::sample_autopilot(const hal::sim::TruthState& s, TimeNs t) {
  const hal::sim::AutopilotReading r = autopilot_.sample(s, hal::to_seconds(imu_period_));
  msg::AttitudeSample a;
  a.t_ns = t;
  a.roll_rad = r.roll;
  a.pitch_rad = r.pitch;
  a.yaw_rad = r.yaw;
  attitude_q_.push(a, t + cfg_.autopilot_latency);
  msg::ImuSample m;
  m.t_ns = t;
  for (int i = 0; i < 3; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    m.acc_m_s2[k] = r.acc[i];
    m.gyro_rad_s[k] = r.gyro[i];
  }
  imu_q_.push(m, t + cfg_.autopilot_latency);
  ++stats_.imu;
}

void SimulatedSensors::sample_baro(const hal::sim::TruthState& s, TimeNs t) {
  const double h = baro_model_.sample(s, 1.0 / cfg_.baro_spec.rate_hz);
  baro_q_.push({t, h, s.velocity.z()}, t + cfg_.baro_latency);
  ++stats_.baro;
}

void SimulatedSensors::sample_scan(const hal::sim::TruthState& s, TimeNs t) {
  const std::uint64_t k = scan_index_++;
  if (laser_unplugged_) {
    ++stats_.scans_unplugged;
    return;
  }
  Eigen::Isometry3d T_WB = Eigen::Isometry3d::Identity();
  T_WB.linear() = rotation(s.roll, s.pitch, s.yaw);
  T_WB.translation() = s.position;
  const hal::replay::ScanRecord rec = scanner_.scan(hold_, t, T_WB, hal::kit::stream_seed(scan_seed_, k));
  const hal::replay::LaserCalibration& c = scanner_.model().calibration;
  msg::LaserScan& out = *scan_buffer_;
  const int n = std::min<int>(c.beams, static_cast<int>(msg::kMaxScanSteps));
  out.count = static_cast<std::uint16_t>(n);
  out.first_step = 0;
  out.scan_period_ns = scan_period_;
  out.step_period_ns = scan_period_ / 1024;
  // One pose per scan: its time is the middle beam's (estimation::loop::to_fusion stamps there).
  out.stamp_ns = t - out.step_period_ns * (n / 2);
  out.arrival_ns = t + cfg_.scan_latency;
  out.sequence = k;
  out.sensor_time_ms = static_cast<std::uint32_t>((out.stamp_ns / 1'000'000) & 0xFFFFFF);
  int first = 0, last = n - 1;
  firmware::horizontal_beams(c, first, last);
  int returns = 0, measured = 0;
  for (int i = 0; i < n; ++i) {
    const std::size_t j = static_cast<std::size_t>(i);
    const float r = rec.ranges[j];
    out.angle_rad[j] = static_cast<float>(c.angle_min + c.angle_increment * i);
    std::uint8_t flags = 0;
    for (int m = 0; m < c.mirror_count && m < 2; ++m) {
      if (i >= c.mirror[m].first_beam && i <= c.mirror[m].last_beam) flags |= m == 0 ? msg::kBeamMirrorA : msg::kBeamMirrorB;
    }
    const bool ok = std::isfinite(r);
    if (ok) {
      flags |= msg::kBeamValid;
      out.range_m[j] = r;
      out.raw[j] = static_cast<std::uint16_t>(std::lround(static_cast<double>(r) * 1000.0));
      if ((flags & (msg::kBeamMirrorA | msg::kBeamMirrorB)) != 0) ++stats_.mirror_returns;
    } else {
      out.range_m[j] = std::numeric_limits<float>::quiet_NaN();
      out.raw[j] = 0;
    }
    out.flags[j] = flags;
    if (i >= first && i <= last && i >= scanner_.model().first_measured && i <= scanner_.model().last_measured) {
      ++measured;
      returns += ok ? 1 : 0;
    }
  }
  horizontal_returns_ += static_cast<std::uint64_t>(returns);
  horizontal_measured_ += static_cast<std::uint64_t>(measured);
  if (measured > 0 && returns * 10 < measured) ++stats_.scans_nearly_empty;
  scan_q_->push(out, out.arrival_ns);
  ++stats_.scans;
}

void SimulatedSensors::sample_tracker(const hal::sim::TruthState& s, TimeNs t) {
  (void)t;  // s.t: the vehicle is advanced to each tick
  hal::sim::TrackerFix f;
  const hal::sim::TrackerCounts before = tracker_model_.counts();
  const bool sent = tracker_model_.sample(s, tracker_lost_, f);
  const hal::sim::TrackerCounts& after = tracker_model_.counts();
  stats_.tracker_occlusions += after.occlusions - before.occlusions;
  stats_.tracker_lost_packets += after.lost_packets - before.lost_packets;
  stats_.fixes_lost_by_fault += after.lost_by_fault - before.lost_by_fault;
  if (!sent) return;
  ef::TrackerInput fix;
  fix.t = f.t;
  fix.p = f.position;
  fix.sigma = f.sigma;
  tracker_q_.push(fix, f.arrival);
  ++stats_.tracker_fixes;
}

void SimulatedSensors::run_until(hal::sim::SimulatedVehicle& vehicle, TimeNs now, SensorRings& rings) {
  for (;;) {
    TimeNs t = std::numeric_limits<TimeNs>::max();
    t = std::min(t, next_imu_);
    if (cfg_.baro) t = std::min(t, next_baro_);
    if (cfg_.laser) t = std::min(t, next_scan_);
    if (cfg_.tracker) t = std::min(t, next_tracker_);
    if (t > now) break;
    vehicle.advance_to(t);
    const hal::sim::TruthState& s = vehicle.truth();
    if (t == next_imu_) {
      sample_autopilot(s, t);
      next_imu_ += imu_period_;
    }
    if (cfg_.baro && t == next_baro_) {
      sample_baro(s, t);
      next_baro_ += baro_period_;
    }
    if (cfg_.laser && t == next_scan_) {
      sample_scan(s, t);
      next_scan_ += scan_period_;
    }
    if (cfg_.tracker && t == next_tracker_) {
      sample_tracker(s, t);
      next_tracker_ += tracker_period_;
    }
  }
  vehicle.advance_to(now);
  // A full ring drops the sample, as a driver does when the loop falls behind.
  attitude_q_.deliver(now, [&](const msg::AttitudeSample& a) { rings.attitude.try_push(a); });
  imu_q_.deliver(now, [&](const msg::ImuSample& a) { rings.imu.try_push(a); });
  baro_q_.deliver(now, [&](const msg::HeightSample& a) { rings.baro.try_push(a); });
  scan_q_->deliver(now, [&](const msg::LaserScan& a) { rings.scans.try_push(a); });
  tracker_q_.deliver(now, [&](const ef::TrackerInput& a) { rings.tracker.try_push(a); });
}

SensorStats SimulatedSensors::stats() const {
  SensorStats s = stats_;
  s.horizontal_return_fraction =
      horizontal_measured_ > 0 ? static_cast<double>(horizontal_returns_) / static_cast<double>(horizontal_measured_)
                               : 0.0;
  return s;
}

}  // namespace firmware::sim
