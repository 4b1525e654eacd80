#include "estimation/fusion/fusion_core.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace estimation::fusion {
namespace {

constexpr TimeNs kNever = std::numeric_limits<TimeNs>::max();
constexpr TimeNs kMs = 1'000'000;
constexpr double kGravity = 9.81;
constexpr double kPi = 3.14159265358979323846;

int index(Source s) { return static_cast<int>(s); }
// The filter's floor state of a floor-seeing source (-1: not one).
int floor_index(Source s) { return s == Source::mirror_height ? 0 : s == Source::rangefinder ? 1 : -1; }

// Times outside [0, 2^62] ns (146 years) are not from a monotonic clock.
constexpr TimeNs kMaxTime = TimeNs{1} << 62;
bool sane_time(TimeNs t) { return t >= 0 && t <= kMaxTime; }

}  // namespace

const char* to_string(Source s) {
  switch (s) {
    case Source::ground_camera: return "ground_camera";
    case Source::laser: return "laser";
    case Source::mirror_height: return "mirror_height";
    case Source::baro: return "baro";
    case Source::rangefinder: return "rangefinder";
    case Source::tracker: return "tracker";
  }
  return "?";
}

const char* to_string(OutReason r) {
  switch (r) {
    case OutReason::none: return "active";
    case OutReason::disabled: return "disabled";
    case OutReason::never_seen: return "never_seen";
    case OutReason::timeout: return "timeout";
    case OutReason::reported_invalid: return "reported_invalid";
    case OutReason::innovation: return "innovation";
    case OutReason::holdoff: return "holdoff";
  }
  return "?";
}

const char* to_string(InputFault f) {
  switch (f) {
    case InputFault::none: return "none";
    case InputFault::accel_sign:
      return "accelerometer reads about -g on z: gravity (the sFly sign), not the specific force (+g level and "
             "still); IMU refused";
    case InputFault::gyro_attitude:
      return "gyro's integral disagrees with the attitude stream (roll/pitch, or a turn the other way: units, sign or axes); IMU refused";
    case InputFault::height_contradicts:
      return "a floor-seeing height is metres from the height the other height sources hold; refused";
  }
  return "?";
}

std::array<HealthConfig, kSourceCount> FusionConfig::default_health() {
  std::array<HealthConfig, kSourceCount> h{};
  // Ground camera at 20 Hz, laser at 10 Hz: out after three bad samples, or
  // after a few missed periods; back after a second of good ones.
  h[index(Source::ground_camera)] = {300 * kMs, 1000 * kMs, 3, 0.1, 16.27};
  h[index(Source::laser)] = {500 * kMs, 1000 * kMs, 3, 0.1, 16.27};
  h[index(Source::mirror_height)] = {500 * kMs, 1000 * kMs, 5, 0.1, 10.83};
  h[index(Source::baro)] = {500 * kMs, 2000 * kMs, 10, 0.05, 10.83};
  h[index(Source::rangefinder)] = {500 * kMs, 1000 * kMs, 5, 0.1, 10.83};
  h[index(Source::tracker)] = {1000 * kMs, 500 * kMs, 3, 0.2, 16.27};
  return h;
}

FusionCore::FusionCore(const FusionConfig& config)
    : config_(config),
      filter_(config.noise),
      forward_(config.noise),
      attitude_q_(static_cast<std::size_t>(config.attitude_capacity)),
      imu_q_(static_cast<std::size_t>(config.imu_capacity)),
      baro_q_(static_cast<std::size_t>(config.height_capacity)),
      range_q_(static_cast<std::size_t>(config.height_capacity)),
      mirror_q_(static_cast<std::size_t>(config.laser_capacity)),
      laser_q_(static_cast<std::size_t>(config.laser_capacity)),
      camera_q_(static_cast<std::size_t>(config.odometry_capacity)),
      tracker_q_(static_cast<std::size_t>(config.tracker_capacity)) {
  for (int i = 0; i < kSourceCount; ++i) {
    health_[static_cast<std::size_t>(i)] =
        SourceHealth(config.health[static_cast<std::size_t>(i)], config.enabled[static_cast<std::size_t>(i)]);
  }
  if (!config_.mirror_heights) {
    health_[static_cast<std::size_t>(index(Source::mirror_height))] =
        SourceHealth(config.health[static_cast<std::size_t>(index(Source::mirror_height))], false);
  }
  for (int i = 0; i < kSourceCount; ++i) out_.sources[static_cast<std::size_t>(i)] = health_[static_cast<std::size_t>(i)].status();
}

void FusionCore::initialise(TimeNs t, const Eigen::Vector3d& position, double yaw, const Eigen::Vector3d& velocity) {
  if (!sane_time(t) || !position.allFinite() || !std::isfinite(yaw) || !velocity.allFinite()) {
    ++invalid_;
    return;
  }
  filter_.initialise(t, position, yaw, config_.initial, velocity);
}

template <typename Q, typename T>
void FusionCore::push_to(Q& q, const T& in, bool well_formed) {
  if (!well_formed || !sane_time(in.t)) {
    ++invalid_;
    return;
  }
  if (filter_.initialised() && in.t < filter_.time()) {
    ++late_;
    return;
  }
  // Each stream must come in its own time order.
  if (!q.empty() && in.t < q.at(q.size() - 1).t) {
    ++invalid_;
    return;
  }
  if (!q.push(in)) ++overflow_;
}

void FusionCore::push_attitude(const AttitudeInput& in) {
  push_to(attitude_q_, in, std::isfinite(in.roll) && std::isfinite(in.pitch) && std::isfinite(in.yaw));
}
void FusionCore::push_imu(const ImuInput& in) { push_to(imu_q_, in, in.gyro.allFinite() && in.accel.allFinite()); }
void FusionCore::push_baro(const HeightInput& in) { push_to(baro_q_, in, true); }
void FusionCore::push_rangefinder(const HeightInput& in) { push_to(range_q_, in, true); }
void FusionCore::push_laser(const OdometryInput& in) { push_to(laser_q_, in, sane_time(in.t_prev)); }
void FusionCore::push_mirror_height(const HeightInput& in) { push_to(mirror_q_, in, true); }
void FusionCore::push_ground_camera(const OdometryInput& in) { push_to(camera_q_, in, sane_time(in.t_prev)); }
void FusionCore::push_tracker(const TrackerInput& in) { push_to(tracker_q_, in, true); }

TimeNs FusionCore::head_time(int stream) const {
  switch (stream) {
    case kAttitude: return attitude_q_.empty() ? kNever : attitude_q_.front().t;
    case kImu: return imu_q_.empty() ? kNever : imu_q_.front().t;
    case kBaro: return baro_q_.empty() ? kNever : baro_q_.front().t;
    case kRange: return range_q_.empty() ? kNever : range_q_.front().t;
    case kMirror: return mirror_q_.empty() ? kNever : mirror_q_.front().t;
    case kLaser: return laser_q_.empty() ? kNever : laser_q_.front().t;
    case kCamera: return camera_q_.empty() ? kNever : camera_q_.front().t;
    case kTracker: return tracker_q_.empty() ? kNever : tracker_q_.front().t;
    default: return kNever;
  }
}

void FusionCore::ensure_initialised(TimeNs t) {
  if (filter_.initialised()) return;
  double yaw = config_.initial_yaw;
  if (config_.initial_yaw_from_attitude) {
    if (have_attitude_) {
      yaw = attitude_.yaw;
    } else if (!attitude_q_.empty()) {
      yaw = attitude_q_.front().yaw;
    }
  }
  FilterInitial init = config_.initial;
  init.height_sigma = config_.auto_initial_height_sigma;
  filter_.initialise(t, config_.initial_position, yaw, init);
}

void FusionCore::predict_to(TimeNs t) {
  const bool imu_fresh = have_imu_ && t - imu_.t <= config_.imu_timeout;
  filter_.predict(t, imu_fresh ? &imu_ : nullptr, attitude_.roll, attitude_.pitch);
  out_.imu_ok = imu_fresh;
}

bool FusionCore::imu_usable(const ImuInput& in) {
  // The accelerometer's sign: its z averaged over the window (from the first
  // sample, so a log in the wrong convention is refused from its start).
  const double dt = last_imu_check_ < 0 ? 0.0 : static_cast<double>(in.t - last_imu_check_) * 1e-9;
  const double window = static_cast<double>(config_.accel_sign_window) * 1e-9;
  if (accel_samples_ == 0) {
    accel_z_mean_ = in.accel.z();
  } else {
    accel_z_mean_ += std::min(1.0, window > 0.0 ? dt / window : 1.0) * (in.accel.z() - accel_z_mean_);
  }
  ++accel_samples_;
  const bool accel_bad = accel_z_mean_ < -config_.accel_sign_fraction * kGravity;

  // The gyro against the attitude: integrate roll and pitch through the Euler
  // kinematics on the autopilot's attitude, compare with its change.
  if (have_attitude_ && config_.gyro_check_window > 0) {
    if (gyro_window_start_ < 0) {
      gyro_window_start_ = in.t;
      gyro_roll_ = gyro_pitch_ = gyro_yaw_ = 0.0;
      att_roll0_ = attitude_.roll;
      att_pitch0_ = attitude_.pitch;
      att_yaw0_ = attitude_.yaw;
    } else {
      const double sr = std::sin(attitude_.roll), cr = std::cos(attitude_.roll);
      const double tp = std::tan(std::clamp(attitude_.pitch, -1.4, 1.4));
      const Eigen::Vector3d& w = in.gyro;
      gyro_roll_ += dt * (w.x() + (w.y() * sr + w.z() * cr) * tp);
      gyro_pitch_ += dt * (w.y() * cr - w.z() * sr);
      gyro_yaw_ += dt * (w.y() * sr + w.z() * cr) / std::cos(std::clamp(attitude_.pitch, -1.4, 1.4));
      if (in.t - gyro_window_start_ >= config_.gyro_check_window) {
        const double dr = std::remainder(attitude_.roll - att_roll0_, 2.0 * kPi);
        const double dp = std::remainder(attitude_.pitch - att_pitch0_, 2.0 * kPi);
        const double dy = std::remainder(attitude_.yaw - att_yaw0_, 2.0 * kPi);
        const double error = std::hypot(gyro_roll_ - dr, gyro_pitch_ - dp);
        const double motion = std::hypot(dr, dp) + std::hypot(gyro_roll_, gyro_pitch_);
        // The attitude's yaw is the autopilot's compass-aided heading (wrong
        // by 0.1 rad a second for seconds in DS4's render): only a turn the
        // two see in opposite directions counts.
        const bool yaw_reversed = std::abs(dy) > config_.gyro_check_min_turn &&
                                  std::abs(gyro_yaw_) > config_.gyro_check_min_turn && dy * gyro_yaw_ < 0.0;
        if (motion >= config_.gyro_check_min_motion || yaw_reversed) {  // else the window says nothing
          const bool bad = yaw_reversed ||
                           (error > config_.gyro_check_ratio * motion && error > config_.gyro_check_min_error);
          gyro_bad_windows_ = bad ? gyro_bad_windows_ + 1 : 0;
          gyro_good_windows_ = bad ? 0 : gyro_good_windows_ + 1;
          if (gyro_bad_windows_ >= config_.gyro_check_bad_windows) gyro_fault_ = true;
          if (gyro_good_windows_ >= config_.gyro_check_bad_windows) gyro_fault_ = false;
        }
        gyro_window_start_ = in.t;
        gyro_roll_ = gyro_pitch_ = gyro_yaw_ = 0.0;
        att_roll0_ = attitude_.roll;
        att_pitch0_ = attitude_.pitch;
        att_yaw0_ = attitude_.yaw;
      }
    }
  }
  last_imu_check_ = in.t;

  checks_.imu = accel_bad ? InputFault::accel_sign : gyro_fault_ ? InputFault::gyro_attitude : InputFault::none;
  if (checks_.imu == InputFault::none) return true;
  ++checks_.imu_refused;
  checks_.faults_seen |= 1u << static_cast<unsigned>(checks_.imu);
  return false;
}

void FusionCore::record_change(const UpdateResult& r) {
  if (r.applied) step_change_ += r.position_change;
}

OdometryInput FusionCore::modelled(Source source, const OdometryInput& in, const OdometryNoise& noise) const {
  OdometryInput m = in;
  const double moved = std::hypot(in.dx, in.dy), turned = std::abs(in.dyaw);
  const double sxy = noise.per_metre * moved, syaw = noise.per_radian * turned;
  m.covariance = m.covariance * noise.scale;
  m.covariance += noise.floor.cwiseProduct(noise.floor).asDiagonal();
  m.covariance += Eigen::Vector3d(sxy * sxy, sxy * sxy, syaw * syaw).asDiagonal();
  if (source == Source::laser && health_[static_cast<std::size_t>(Source::ground_camera)].active()) {
    // Against the camera's cautious model (FusionConfig::laser_xy_inflation_with_camera).
    const double k = config_.laser_xy_inflation_with_camera;
    m.covariance.topLeftCorner<2, 2>() *= k * k;
    m.covariance.topRightCorner<2, 1>() *= k;
    m.covariance.bottomLeftCorner<1, 2>() *= k;
  }
  return m;
}

void FusionCore::fuse_odometry(Source source, int clone, const OdometryInput& in, const OdometryNoise& noise) {
  SourceHealth& h = health(source);
  if (!h.status().enabled) return;
  const std::size_t c = static_cast<std::size_t>(clone);
  if (in.valid && in.t_prev != 0 && in.t_prev == clone_time_[c]) {
    const OdometryInput m = modelled(source, in, noise);
    const UpdateResult r = filter_.update_increment(clone, m, h.config().gate, h.would_fuse());
    h.on_tested(in.t, r.nis, r.passed);
    if (r.applied) {
      h.on_used(in.t);
      record_change(r);
      last_horizontal_ = in.t;
    }
  } else if (in.valid || in.restart) {
    h.on_unjudged(in.t);  // the start of a chain: nothing to compare it with yet
  } else {
    h.on_invalid(in.t, in.detail);
  }
  if (in.valid || in.chain_start) {
    filter_.take_clone(clone);
    clone_time_[c] = in.t;
  }
}

double FusionCore::blended_sigma(Source s, TimeNs t, double sigma, double state_sigma) const {
  const TimeNs since = readmitted_at_[static_cast<std::size_t>(s)];
  if (since < 0 || config_.readmit_blend <= 0) return sigma;
  const double left = 1.0 - static_cast<double>(t - since) / static_cast<double>(config_.readmit_blend);
  if (left <= 0.0) return sigma;
  const double extra = left * config_.readmit_inflation * state_sigma;
  return std::sqrt(sigma * sigma + extra * extra);
}

double FusionCore::horizontal_sigma() const {
  const auto& P = filter_.covariance();
  return std::sqrt(std::max(0.0, 0.5 * (P(FusionFilter::kP, FusionFilter::kP) + P(FusionFilter::kP + 1, FusionFilter::kP + 1))));
}

void FusionCore::note_readmission(Source s, bool was_active, TimeNs t) {
  const SourceStatus& st = health_[static_cast<std::size_t>(s)].status();
  if (!was_active && st.active && st.dropouts > 0) readmitted_at_[static_cast<std::size_t>(s)] = t;
}

bool FusionCore::other_height_holds(Source source, TimeNs t) const {
  for (Source s : {Source::mirror_height, Source::rangefinder, Source::baro, Source::tracker}) {
    if (s == source) continue;
    const TimeNs used = height_used_at_[static_cast<std::size_t>(s)];
    if (used < 0 || t - used > config_.height_valid_timeout) continue;
    if (s == Source::baro &&
        std::sqrt(filter_.covariance()(FusionFilter::kBaro, FusionFilter::kBaro)) > config_.max_baro_offset_sigma)
      continue;
    return true;
  }
  return false;
}

void FusionCore::fuse_height(Source source, const HeightInput& in, bool baro, double sigma) {
  SourceHealth& h = health(source);
  if (!h.status().enabled) return;
  if (!in.valid || !std::isfinite(in.height)) {
    h.on_invalid(in.t, in.detail);
    return;
  }
  const std::size_t k = static_cast<std::size_t>(source);
  const double z = filter_.position().z();
  const double z_sigma = std::sqrt(filter_.covariance()(FusionFilter::kP + 2, FusionFilter::kP + 2));
  // A floor-seeing reading measures z minus the level of what is under it
  // (the filter's floor state; 0 over the floor).
  const int floor = baro ? -1 : floor_index(source);
  const double level = floor >= 0 ? filter_.floor_level(floor) : 0.0;
  if (floor >= 0) {
    if (level != 0.0 && in.t - floor_level_since_[k] > config_.floor_step_hold) {
      // Held too long for an obstacle passed over: it is the floor now.
      filter_.clear_floor_level(floor);
      filter_.reset_height(in.height, sigma);
      step_reset_ = true;
      step_reset_delta_.z() += in.height - z;
      h.force_active(in.t);
      h.on_used(in.t);
      last_vertical_ = height_used_at_[k] = in.t;
      height_rejected_run_[k] = 0;
      return;
    }
    const double step = in.height - (z - level);
    if (std::abs(step) > config_.height_contradiction && other_height_holds(source, in.t)) {
      // Metres from the height the others hold: an input fault, not a floor.
      ++checks_.heights_contradicting;
      checks_.faults_seen |= 1u << static_cast<unsigned>(InputFault::height_contradicts);
      const UpdateResult r = filter_.update_height(in.height, sigma, h.config().gate, false, floor);
      h.on_tested(in.t, r.nis, false);
      height_rejected_run_[k] = 0;
      return;
    }
    const TimeNs used = height_used_at_[k];
    const double new_level = level - step;
    const bool back_on_floor = std::abs(new_level) < config_.floor_step_min;
    if (config_.floor_step_min > 0.0 && imu_ok_now() && used >= 0 && in.t - used <= config_.height_valid_timeout &&
        z_sigma <= config_.floor_step_max_sigma && std::abs(step) > config_.floor_step_min &&
        std::abs(new_level) <= config_.floor_step_max) {
      // The floor under the source stepped (an obstacle, or off it again):
      // not fused; the next readings are, on the new level.
      if (back_on_floor) {
        filter_.clear_floor_level(floor);
      } else {
        filter_.set_floor_level(floor, in.height, sigma);
      }
      floor_level_since_[k] = in.t;
      ++floor_steps_[k];
      ++checks_.floor_steps;
      h.on_unjudged(in.t);
      height_rejected_run_[k] = 0;
      return;
    }
  }
  const bool apply = h.would_fuse();
  const bool was_active = h.active();
  const double s = blended_sigma(source, in.t, sigma, z_sigma);
  const UpdateResult r = baro ? filter_.update_baro(in.height, s, h.config().gate, apply)
                              : filter_.update_height(in.height, s, h.config().gate, apply, floor);
  h.on_tested(in.t, r.nis, r.passed);
  note_readmission(source, was_active, in.t);
  if (r.applied) {
    h.on_used(in.t);
    record_change(r);
    height_used_at_[k] = in.t;
    if (!baro) last_vertical_ = in.t;
  }
  if (baro || r.passed) {
    height_rejected_run_[k] = 0;
    return;
  }
  // Refused readings of the floor that agree with each other: re-anchor.
  const double innovation = in.height - (filter_.position().z() - level);
  if (height_rejected_run_[k] > 0 && std::abs(innovation - height_last_rejected_[k]) > config_.height_reanchor_agreement)
    height_rejected_run_[k] = 0;
  ++height_rejected_run_[k];
  height_last_rejected_[k] = innovation;
  if (height_rejected_run_[k] >= config_.height_reanchor_after) {
    filter_.clear_floor_level(floor);  // the new floor is the one measured from
    filter_.reset_height(in.height, sigma);
    step_reset_ = true;
    step_reset_delta_.z() += in.height - z;
    h.force_active(in.t);
    h.on_used(in.t);
    last_vertical_ = height_used_at_[k] = in.t;
    height_rejected_run_[k] = 0;
  }
}

void FusionCore::fuse_tracker(const TrackerInput& in) {
  SourceHealth& h = health(Source::tracker);
  if (!h.status().enabled) return;
  if (!in.p.allFinite() || !(in.sigma > 0.0)) {
    h.on_invalid(in.t, 0);
    return;
  }
  const bool was_active = h.active();
  const UpdateResult r =
      filter_.update_position(in.p, blended_sigma(Source::tracker, in.t, in.sigma, horizontal_sigma()),
                              h.config().gate, h.would_fuse());
  h.on_tested(in.t, r.nis, r.passed);
  note_readmission(Source::tracker, was_active, in.t);
  if (r.applied) {
    h.on_used(in.t);
    record_change(r);
    last_horizontal_ = in.t;
    last_vertical_ = in.t;
    height_used_at_[static_cast<std::size_t>(Source::tracker)] = in.t;
    tracker_rejected_run_ = 0;
    return;
  }
  if (r.passed) {
    tracker_rejected_run_ = 0;
    return;
  }
  // Rejected. One outlier is just that; a run of fixes that agree with each
  // other but not with the estimate means the estimate has drifted away.
  const Eigen::Vector3d innovation = in.p - filter_.position();
  if (tracker_rejected_run_ > 0 && (innovation - tracker_last_rejected_).norm() > config_.reanchor_agreement) {
    tracker_rejected_run_ = 0;
  }
  ++tracker_rejected_run_;
  tracker_last_rejected_ = innovation;
  if (tracker_rejected_run_ >= config_.reanchor_after) {
    filter_.reset_position(in.p, in.sigma);
    step_reset_ = true;
    step_reset_delta_ += innovation;
    h.force_active(in.t);
    h.on_used(in.t);
    last_horizontal_ = in.t;
    tracker_rejected_run_ = 0;
  }
}

void FusionCore::fuse_head(int stream) {
  const TimeNs t = head_time(stream);
  ensure_initialised(t);
  const bool late = t < filter_.time();
  if (late) {
    ++late_;
  } else {
    // The heading has an absolute reference only through the tracker.
    filter_.set_heading_reference(health(Source::tracker).active());
    predict_to(t);
    switch (stream) {
      case kAttitude:
        attitude_ = attitude_q_.front();
        have_attitude_ = true;
        break;
      case kImu:
        if (imu_usable(imu_q_.front())) {
          imu_ = imu_q_.front();
          have_imu_ = true;
        } else {
          have_imu_ = false;  // the prediction holds velocity (constant-velocity model)
        }
        break;
      case kBaro: fuse_height(Source::baro, baro_q_.front(), true, config_.baro_sigma); break;
      case kRange: {
        HeightInput h = range_q_.front();
        h.height *= std::cos(attitude_.roll) * std::cos(attitude_.pitch);
        fuse_height(Source::rangefinder, h, false, config_.rangefinder_sigma);
        break;
      }
      case kMirror: {
        const HeightInput& m = mirror_q_.front();
        const double sigma = std::max(config_.mirror_height_sigma,
                                      config_.mirror_height_sigma_per_metre * (std::isfinite(m.height) ? std::abs(m.height) : 0.0));
        fuse_height(Source::mirror_height, m, false, sigma);
        break;
      }
      case kLaser:
        fuse_odometry(Source::laser, 1, laser_q_.front(),
                      {config_.laser_floor, config_.laser_scale, config_.laser_per_metre, config_.laser_per_radian});
        break;
      case kCamera:
        fuse_odometry(Source::ground_camera, 0, camera_q_.front(),
                      {config_.ground_camera_floor, config_.ground_camera_scale, config_.ground_camera_per_metre,
                       config_.ground_camera_per_radian});
        break;
      case kTracker: fuse_tracker(tracker_q_.front()); break;
      default: break;
    }
  }
  switch (stream) {
    case kAttitude: attitude_q_.pop(); break;
    case kImu: imu_q_.pop(); break;
    case kBaro: baro_q_.pop(); break;
    case kRange: range_q_.pop(); break;
    case kMirror: mirror_q_.pop(); break;
    case kLaser: laser_q_.pop(); break;
    case kCamera: camera_q_.pop(); break;
    case kTracker: tracker_q_.pop(); break;
    default: break;
  }
}

const FusedEstimate& FusionCore::step(TimeNs now) {
  if (!sane_time(now) || (filter_.initialised() && now < out_.t)) {
    ++invalid_;
    out_.invalid_inputs = invalid_;
    return out_;
  }
  const TimeNs horizon = now - config_.lag;
  step_change_.setZero();
  step_reset_ = false;
  step_reset_delta_.setZero();
  for (;;) {
    int best = -1;
    TimeNs best_t = kNever;
    for (int s = 0; s < kStreams; ++s) {
      const TimeNs t = head_time(s);
      if (t <= horizon && t < best_t) {
        best = s;
        best_t = t;
      }
    }
    if (best < 0) break;
    fuse_head(best);
  }
  if (filter_.initialised()) {
    filter_.set_heading_reference(health(Source::tracker).active());
    predict_to(horizon);
    for (SourceHealth& h : health_) h.check_timeout(horizon);
  }
  publish(now);
  return out_;
}

bool FusionCore::vertical_sound(double height_sigma, double vz_sigma) const {
  if (!(height_sigma <= config_.max_height_sigma) || !(vz_sigma <= config_.max_vertical_velocity_sigma)) return false;
  // Every height source that judges the estimate refuses it (out on the
  // innovation test), and none has been fused for the timeout: the height
  // has run away from them (an IMU in the wrong convention drives it at 2 g).
  bool refusing = false;
  for (Source s : {Source::mirror_height, Source::rangefinder, Source::baro, Source::tracker}) {
    const std::size_t k = static_cast<std::size_t>(s);
    const SourceStatus& st = health_[k].status();
    if (!st.enabled) continue;
    if (height_used_at_[k] >= 0 && filter_.time() - height_used_at_[k] <= config_.height_valid_timeout) return true;
    if (st.reason == OutReason::innovation) refusing = true;
  }
  return !refusing;
}

void FusionCore::publish(TimeNs now) {
  out_.t = now;
  out_.late_inputs = late_;
  out_.overflowed_inputs = overflow_;
  out_.invalid_inputs = invalid_;
  for (int i = 0; i < kSourceCount; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    out_.sources[k] = health_[k].status();
    const int floor = floor_index(static_cast<Source>(i));
    out_.sources[k].floor_level = floor >= 0 && filter_.initialised() ? filter_.floor_level(floor) : 0.0;
    out_.sources[k].floor_steps = floor_steps_[k];
  }
  out_.checks = checks_;
  if (!filter_.initialised()) {
    out_.position_valid = out_.height_valid = out_.vertical_valid = false;
    return;
  }
  const TimeNs tf = filter_.time();
  out_.t_filter = tf;

  // Predict forward to now: through the IMU samples still queued, and (while
  // the camera is fused) through the camera increments already queued. Those
  // arrive 20-25 ms after their frame but are fused only once the lag has
  // passed; a copy of the filter is predicted on the IMU to each in turn and
  // corrected by it as the filter will be (same model, same gate), then its
  // mean goes on to now on the IMU. The filter itself is not touched.
  double roll = attitude_.roll, pitch = attitude_.pitch;
  if (!attitude_q_.empty()) {
    roll = attitude_q_.at(attitude_q_.size() - 1).roll;
    pitch = attitude_q_.at(attitude_q_.size() - 1).pitch;
  }
  const ImuInput* cur = (have_imu_ && tf - imu_.t <= config_.imu_timeout) ? &imu_ : nullptr;
  TimeNs t = tf;
  // IMU samples refused for a fault do not drive the forward prediction either.
  const std::size_t queued = checks_.imu == InputFault::none ? imu_q_.size() : 0;
  std::size_t next_imu = 0;
  bool forked = false;
  const SourceHealth& camera = health_[static_cast<std::size_t>(index(Source::ground_camera))];
  if (config_.publish_through_camera && camera.status().enabled && camera.active()) {
    const OdometryNoise noise{config_.ground_camera_floor, config_.ground_camera_scale,
                              config_.ground_camera_per_metre, config_.ground_camera_per_radian};
    TimeNs chain = clone_time_[0];
    for (std::size_t k = 0; k < camera_q_.size(); ++k) {
      const OdometryInput& c = camera_q_.at(k);
      if (c.t > now || c.t <= t || !c.valid || c.t_prev == 0 || c.t_prev != chain) break;
      if (!forked) {
        forward_ = filter_;
        forked = true;
      }
      for (; next_imu < queued; ++next_imu) {
        const ImuInput& next = imu_q_.at(next_imu);
        if (next.t > c.t) break;
        if (next.t <= t) continue;
        forward_.predict(next.t, cur != nullptr && next.t - cur->t <= config_.imu_timeout ? cur : nullptr, roll, pitch);
        t = next.t;
        cur = &next;
      }
      forward_.predict(c.t, cur != nullptr && c.t - cur->t <= config_.imu_timeout ? cur : nullptr, roll, pitch);
      t = c.t;
      const UpdateResult r =
          forward_.update_increment(0, modelled(Source::ground_camera, c, noise), camera.config().gate, true);
      if (!r.applied) break;  // the filter will refuse it too: the chain ends here
      forward_.take_clone(0);
      chain = c.t;
    }
  }
  FusionFilter::Vector x = forked ? forward_.state() : filter_.state();
  for (; next_imu < queued; ++next_imu) {
    const ImuInput& next = imu_q_.at(next_imu);
    if (next.t > now) break;
    if (next.t <= t) continue;
    FusionFilter::propagate_mean(x, static_cast<double>(next.t - t) * 1e-9, cur, roll, pitch);
    t = next.t;
    cur = &next;
  }
  if (cur != nullptr && now - cur->t > config_.imu_timeout) cur = nullptr;
  if (now > t) FusionFilter::propagate_mean(x, static_cast<double>(now - t) * 1e-9, cur, roll, pitch);

  out_.position = x.segment<3>(FusionFilter::kP);
  out_.velocity = x.segment<3>(FusionFilter::kV);
  out_.yaw = x(FusionFilter::kYaw);
  out_.roll = roll;
  out_.pitch = pitch;
  out_.covariance = filter_.covariance().topLeftCorner<7, 7>();
  const double tau = static_cast<double>(now - tf) * 1e-9;
  const double qa = config_.noise.accel_sigma * config_.noise.accel_sigma;
  for (int i = 0; i < 3; ++i) {
    out_.covariance(i, i) += qa * tau * tau * tau / 3.0;
    out_.covariance(3 + i, 3 + i) += qa * tau;
  }
  out_.position_sigma = std::sqrt(std::max(0.0, 0.5 * (out_.covariance(0, 0) + out_.covariance(1, 1))));
  out_.height_above_floor = out_.position.z();

  const double velocity_sigma = std::sqrt(std::max(0.0, 0.5 * (out_.covariance(3, 3) + out_.covariance(4, 4))));
  out_.vertical_valid = vertical_sound(std::sqrt(std::max(0.0, out_.covariance(2, 2))),
                                       std::sqrt(std::max(0.0, out_.covariance(5, 5))));
  out_.position_valid = last_horizontal_ >= 0 && tf - last_horizontal_ <= config_.position_valid_timeout &&
                        out_.position_sigma <= config_.max_position_sigma &&
                        velocity_sigma <= config_.max_velocity_sigma && out_.vertical_valid;
  // The baro alone keeps height, but only relative to where a floor-seeing
  // source last put it; it counts once such a source has been fused.
  const bool baro_on = health_[static_cast<std::size_t>(index(Source::baro))].active();
  out_.height_valid = last_vertical_ >= 0 && (tf - last_vertical_ <= config_.height_valid_timeout || baro_on) &&
                      out_.vertical_valid;

  const Eigen::Vector3d jump = step_change_ + step_reset_delta_;
  if (step_reset_ || jump.norm() > config_.reset_threshold) {
    ++out_.reset_count;
    out_.reset_delta = jump;
  }
}

}  // namespace estimation::fusion
