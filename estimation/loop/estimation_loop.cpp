#include "estimation/loop/estimation_loop.hpp"

#include <cmath>
#include <limits>

namespace estimation::loop {

fusion::AttitudeInput to_fusion(const msg::AttitudeSample& s) {
  return {s.t_ns, s.roll_rad, s.pitch_rad, s.yaw_rad};
}

fusion::ImuInput to_fusion(const msg::ImuSample& s) {
  fusion::ImuInput in;
  in.t = s.t_ns;
  in.gyro = Eigen::Vector3d(s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]);
  in.accel = Eigen::Vector3d(s.acc_m_s2[0], s.acc_m_s2[1], s.acc_m_s2[2]);
  return in;
}

fusion::HeightInput to_fusion(const msg::HeightSample& s) {
  return {s.t_ns, s.height_m, std::isfinite(s.height_m), 0};
}

fusion::HeightInput to_fusion(const msg::RangeSample& s) {
  return {s.time, static_cast<double>(s.range), s.valid(), static_cast<std::uint8_t>(s.validity)};
}

void to_fusion(const msg::LaserScan& s, fusion::ScanInput& out) {
  const int n = std::min<int>(s.count, laser::kMaxBeams);
  out.t = s.stamp_ns + s.step_period_ns * (n / 2);
  out.count = n;
  out.angle_min = n > 0 ? static_cast<double>(s.angle_rad[0]) : 0.0;
  out.angle_increment = n > 1 ? static_cast<double>(s.angle_rad[1]) - static_cast<double>(s.angle_rad[0]) : 0.0;
  for (int i = 0; i < n; ++i) out.ranges[static_cast<std::size_t>(i)] = s.range_m[static_cast<std::size_t>(i)];
}

msg::VehicleEstimate to_control(const fusion::FusedEstimate& e) {
  msg::VehicleEstimate v;
  v.stamp = e.t;
  v.position = e.position;
  v.velocity = e.velocity;
  v.roll = e.roll;
  v.pitch = e.pitch;
  v.yaw = e.yaw;
  v.position_valid = e.position_valid;
  v.position_sigma = e.position_sigma;
  v.height = e.height_above_floor;
  v.height_valid = e.height_valid;
  v.reset_count = e.reset_count;
  v.reset_delta = e.reset_delta;
  return v;
}

EstimationLoop::EstimationLoop(const fusion::FusionConfig& config, LoopSources sources, LoopOutputs outputs)
    : core_(config), in_(sources), out_(outputs) {}

void EstimationLoop::log(const Record& r) {
  if (out_.log == nullptr) return;
  if (block_.size + kMaxRecordBytes > LogBlock::kCapacity) flush_log();
  block_.size += static_cast<std::uint32_t>(
      encode(r, std::span<std::uint8_t>(block_.bytes.data() + block_.size, LogBlock::kCapacity - block_.size)));
}

void EstimationLoop::flush_log() {
  if (out_.log == nullptr || block_.size == 0) return;
  if (out_.log->try_push(block_)) {
    ++counters_.log_blocks;
  } else {
    ++counters_.log_blocks_dropped;
  }
  block_.size = 0;
}

template <typename T, typename F>
void EstimationLoop::drain(hal::SpscRing<T>* ring, F&& f) {
  if (ring == nullptr) return;
  // Bounded by what is there now: a producer faster than the loop cannot keep it here.
  for (std::size_t n = ring->size_approx(); n > 0; --n) {
    const T* s = ring->front();
    if (s == nullptr) break;
    f(*s);
    ring->pop_front();
    ++counters_.samples;
  }
}

void EstimationLoop::initialise(TimeNs t, const Eigen::Vector3d& position, double yaw, const Eigen::Vector3d& velocity) {
  InitialiseRecord r{t, position, yaw, velocity};
  record_ = r;
  log(record_);
  core_.initialise(t, position, yaw, velocity);
}

void EstimationLoop::step(const hal::Tick& tick) {
  drain(in_.attitude, [&](const msg::AttitudeSample& s) {
    const fusion::AttitudeInput a = to_fusion(s);
    record_ = a;
    log(record_);
    core_.push_attitude(a);
    if (out_.camera_attitude != nullptr && !out_.camera_attitude->try_push(a)) ++counters_.camera_forward_dropped;
    if (out_.laser_attitude != nullptr && !out_.laser_attitude->try_push(a)) ++counters_.laser_forward_dropped;
  });
  drain(in_.imu, [&](const msg::ImuSample& s) {
    const fusion::ImuInput a = to_fusion(s);
    record_ = a;
    log(record_);
    core_.push_imu(a);
    if (out_.camera_imu != nullptr && !out_.camera_imu->try_push(a)) ++counters_.camera_forward_dropped;
  });
  drain(in_.baro, [&](const msg::HeightSample& s) {
    const fusion::HeightInput h = to_fusion(s);
    record_ = BaroRecord{h};
    log(record_);
    core_.push_baro(h);
  });
  drain(in_.range, [&](const msg::RangeSample& s) {
    const fusion::HeightInput h = to_fusion(s);
    record_ = RangefinderRecord{h};
    log(record_);
    core_.push_rangefinder(h);
  });
  drain(in_.mirror_height, [&](const fusion::HeightInput& h) {
    record_ = MirrorHeightRecord{h};
    log(record_);
    core_.push_mirror_height(h);
  });
  drain(in_.laser, [&](const fusion::OdometryInput& s) {
    record_ = LaserRecord{s};
    log(record_);
    core_.push_laser(s);
  });
  drain(in_.ground_camera, [&](const fusion::OdometryInput& s) {
    record_ = s;
    log(record_);
    core_.push_ground_camera(s);
  });
  drain(in_.tracker, [&](const fusion::TrackerInput& s) {
    record_ = s;
    log(record_);
    core_.push_tracker(s);
  });

  record_ = StepRecord{tick.now};
  log(record_);
  const fusion::FusedEstimate& e = core_.step(tick.now);
  record_ = EstimateRecord::of(e);
  log(record_);
  if (out_.control != nullptr) out_.control->write(to_control(e));
  if (out_.telemetry != nullptr) out_.telemetry->write(e);
  if (out_.camera_height != nullptr && e.height_valid &&
      !out_.camera_height->try_push(fusion::HeightInput{e.t, e.height_above_floor, true, 0}))
    ++counters_.camera_forward_dropped;
  ++counters_.cycles;
  // A block goes to the writer when it is full (log()) or every few cycles,
  // so a crash loses at most that much of the log.
  if (counters_.cycles % kFlushEveryCycles == 0) flush_log();
}

}  // namespace estimation::loop
