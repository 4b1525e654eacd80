#include "firmware/sim/sim_sensors.hpp"
#include "firmware/vehicle_config.hpp"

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
constexpr double kG = 9.81;

using hal::kit::stream_seed;

Eigen::Matrix3d rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// One Ornstein-Uhlenbeck step of stationary standard deviation sigma.
double ou_step(double x, double sigma, double tau_s, double dt, double unit) {
  if (sigma <= 0.0 || tau_s <= 0.0) return 0.0;
  const double a = std::exp(-dt / tau_s);
  return a * x + sigma * std::sqrt(1.0 - a * a) * unit;
}

// The beams between the two mirror sectors (they look at the walls).
hal::sim::laser::CargoHold hold_for(const SimSensorsConfig& cfg, const hal::sim::HoldParams& box,
                                    const std::vector<Eigen::Vector3d>& path, std::uint64_t seed) {
  // make_hold puts the walls `margin` beyond the extent of the path it is
  // given: hand it the box shrunk by the margin (and the ceiling minus the
  // 1.5 m it keeps above the path), plus the flight path clamped into that.
  hal::sim::laser::HoldSpec spec = cfg.hold;
  spec.seed = stream_seed(seed, 11);
  spec.margin = 2.0;
  spec.margin_jitter = 0.0;
  spec.ceiling = 0.0;
  const Eigen::Vector3d lo(box.min.x() + spec.margin, box.min.y() + spec.margin, box.min.z());
  const Eigen::Vector3d hi(box.max.x() - spec.margin, box.max.y() - spec.margin, box.max.z() - 1.5);
  std::vector<Eigen::Vector3d> p;
  p.reserve(path.size() + 2);
  p.push_back(lo);
  p.push_back(hi);
  for (const auto& q : path) p.push_back(q.cwiseMax(lo).cwiseMin(hi));
  hal::sim::laser::CargoHold h = hal::sim::laser::make_hold(spec, p);
  h.x0 = box.min.x();
  h.x1 = box.max.x();
  h.y0 = box.min.y();
  h.y1 = box.max.y();
  h.ceiling = box.max.z();
  return h;
}
}  // namespace

ef::FusionConfig fusion_config_for(const SimSensorsConfig& sensors) {
  ef::FusionConfig c;
  const auto idx = [](ef::Source s) { return static_cast<std::size_t>(s); };
  const hal::sim::laser::ScannerModel model = hal::sim::laser::pelican_urg();
  const hal::replay::LaserCalibration& l = model.calibration;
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
        hal::sim::laser::ScannerModel m = hal::sim::laser::pelican_urg();
        m.noise = config.scanner;
        return m;
      }()),
      imu_rng_{stream_seed(seed, 21)},
      baro_rng_{stream_seed(seed, 22)},
      tracker_rng_{stream_seed(seed, 23)},
      scan_seed_(stream_seed(seed, 24)),
      imu_period_(hal::period_from_hz(config.imu_hz)),
      baro_period_(hal::period_from_hz(config.baro_spec.rate_hz)),
      scan_period_(hal::period_from_hz(scanner_.model().calibration.rate_hz)),
      tracker_period_(hal::period_from_hz(config.tracker_spec.rate_hz)),
      next_scan_(config.scan_phase),
      scan_q_(std::make_unique<DelayLine<msg::LaserScan, 4>>()),
      scan_buffer_(std::make_unique<msg::LaserScan>()) {
  for (int i = 0; i < 3; ++i) {
    accel_bias_[i] = cfg_.accel_bias * (2.0 * imu_rng_.uniform_nonzero() - 1.0);
    gyro_bias_[i] = cfg_.gyro_bias * (2.0 * imu_rng_.uniform_nonzero() - 1.0);
  }
  roll_error_ = cfg_.tilt_error * imu_rng_.normal();
  pitch_error_ = cfg_.tilt_error * imu_rng_.normal();
  yaw_error_ = cfg_.yaw_error * imu_rng_.normal();
  baro_zero_ = cfg_.baro_spec.zero_range * (2.0 * baro_rng_.uniform_nonzero() - 1.0);
}

void SimulatedSensors::sample_autopilot(const hal::sim::TruthState& s, TimeNs t) {
  const double dt = hal::to_seconds(imu_period_);
  roll_error_ = ou_step(roll_error_, cfg_.tilt_error, cfg_.tilt_error_tau_s, dt, imu_rng_.normal());
  pitch_error_ = ou_step(pitch_error_, cfg_.tilt_error, cfg_.tilt_error_tau_s, dt, imu_rng_.normal());
  yaw_error_ = ou_step(yaw_error_, cfg_.yaw_error, cfg_.yaw_error_tau_s, dt, imu_rng_.normal());

  msg::AttitudeSample a;
  a.t_ns = t;
  a.roll_rad = s.roll + roll_error_ + cfg_.attitude_noise * imu_rng_.normal();
  a.pitch_rad = s.pitch + pitch_error_ + cfg_.attitude_noise * imu_rng_.normal();
  a.yaw_rad = hal::kit::wrap_angle(s.yaw + yaw_error_ + cfg_.attitude_noise * imu_rng_.normal());
  attitude_q_.push(a, t + cfg_.autopilot_latency);

  // Acceleration over the last interval; specific force in the body frame.
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  if (prev_imu_t_ >= 0 && t > prev_imu_t_) acc = (s.velocity - prev_velocity_) / hal::to_seconds(t - prev_imu_t_);
  prev_velocity_ = s.velocity;
  prev_imu_t_ = t;
  const Eigen::Matrix3d R = rotation(s.roll, s.pitch, s.yaw);
  const Eigen::Vector3d f = R.transpose() * (acc + Eigen::Vector3d(0, 0, kG));
  // Body rates from the Euler angle rates (R = Rz Ry Rx).
  const double sr = std::sin(s.roll), cr = std::cos(s.roll), sp = std::sin(s.pitch), cp = std::cos(s.pitch);
  const Eigen::Vector3d w(s.roll_rate - sp * s.yaw_rate, cr * s.pitch_rate + sr * cp * s.yaw_rate,
                          -sr * s.pitch_rate + cr * cp * s.yaw_rate);
  msg::ImuSample m;
  m.t_ns = t;
  for (int i = 0; i < 3; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    m.acc_m_s2[k] = f[i] + accel_bias_[i] + cfg_.accel_noise * imu_rng_.normal();
    m.gyro_rad_s[k] = w[i] + gyro_bias_[i] + cfg_.gyro_noise * imu_rng_.normal();
  }
  imu_q_.push(m, t + cfg_.autopilot_latency);
  ++stats_.imu;
}

void SimulatedSensors::sample_baro(const hal::sim::TruthState& s, TimeNs t) {
  const hal::sim::laser::BaroSpec& b = cfg_.baro_spec;
  baro_bias_ += b.drift * std::sqrt(1.0 / b.rate_hz / 60.0) * baro_rng_.normal();
  const double noise = b.noise * baro_rng_.normal();
  baro_q_.push({t, s.position.z() + baro_zero_ + baro_bias_ + noise, s.velocity.z()}, t + cfg_.baro_latency);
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
  const hal::replay::ScanRecord rec = scanner_.scan(hold_, t, T_WB, stream_seed(scan_seed_, k));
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
  const hal::sim::laser::TrackerSpec& spec = cfg_.tracker_spec;
  // Every draw happens on every tick, so one probability's change does not reshuffle the rest.
  const double occ_draw = tracker_rng_.uniform_nonzero(), occ_len = tracker_rng_.uniform_nonzero();
  const double loss_draw = tracker_rng_.uniform_nonzero(), lat_draw = tracker_rng_.uniform_nonzero();
  Eigen::Vector3d n;
  for (int i = 0; i < 3; ++i) n[i] = tracker_rng_.normal();  // in order: arguments' order is unspecified
  const double p_occlusion = spec.occlusions_per_minute / 60.0 / spec.rate_hz;
  if (t >= occluded_until_ && occ_draw < p_occlusion) {
    ++stats_.tracker_occlusions;
    occluded_until_ =
        t + hal::from_seconds(spec.occlusion_min_s + occ_len * (spec.occlusion_max_s - spec.occlusion_min_s));
  }
  if (t < occluded_until_) return;
  if (loss_draw < spec.packet_loss) {
    ++stats_.tracker_lost_packets;
    return;
  }
  if (tracker_lost_) {
    ++stats_.fixes_lost_by_fault;
    return;
  }
  const double latency = spec.latency_min_s + lat_draw * (spec.latency_max_s - spec.latency_min_s);
  const TimeNs arrival = std::max(t + hal::from_seconds(latency), last_fix_arrival_);
  last_fix_arrival_ = arrival;
  ef::TrackerInput fix;
  fix.t = t;
  fix.p = s.position + spec.sigma * n;
  fix.sigma = spec.sigma;
  tracker_q_.push(fix, arrival);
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
