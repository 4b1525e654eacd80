#include "estimation/laser/laser_odometer.hpp"

#include <cmath>

namespace estimation::laser {
namespace {

// Covariance of compose(a, b) from those of a and b (first order).
Eigen::Matrix3d compose_covariance(const Pose2& a, const Eigen::Matrix3d& cov_a, const Pose2& b,
                                   const Eigen::Matrix3d& cov_b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  Eigen::Matrix3d Ja = Eigen::Matrix3d::Identity();
  Ja(0, 2) = -s * b.x - c * b.y;
  Ja(1, 2) = c * b.x - s * b.y;
  Eigen::Matrix3d Jb = Eigen::Matrix3d::Identity();
  Jb(0, 0) = c;
  Jb(0, 1) = -s;
  Jb(1, 0) = s;
  Jb(1, 1) = c;
  return Ja * cov_a * Ja.transpose() + Jb * cov_b * Jb.transpose();
}

Eigen::Matrix3d rotate_covariance(const Eigen::Matrix3d& cov, double yaw) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R(0, 0) = std::cos(yaw);
  R(0, 1) = -std::sin(yaw);
  R(1, 0) = std::sin(yaw);
  R(1, 1) = std::cos(yaw);
  return R * cov * R.transpose();
}

}  // namespace

const char* to_string(LaserReason reason) {
  switch (reason) {
    case LaserReason::ok: return "ok";
    case LaserReason::first_scan: return "first scan (keyframe)";
    case LaserReason::too_few_points: return "too few valid ranges";
    case LaserReason::no_overlap: return "too little overlap with the keyframe";
    case LaserReason::not_converged: return "scan matching did not converge";
    case LaserReason::bad_residual: return "scan matching residual too large";
    case LaserReason::jump: return "match far from the motion prediction";
  }
  return "unknown";
}

LaserOdometer::LaserOdometer(LaserOdometerConfig config) : config_(config), matcher_(config.matcher) {}

void LaserOdometer::reset(const Pose2& pose) {
  start_pose_ = pose;
  has_keyframe_ = false;
  last_pose_ = pose;
  last_cov_.setZero();
  velocity_increment_ = Pose2{};
  velocity_dt_ = 0;
  last_match_cov_.setZero();
}

Pose2 LaserOdometer::predicted_increment(TimeNs t) const {
  if (!(config_.max_speed > 0.0)) return velocity_increment_;  // off: the last increment again, per scan
  if (velocity_dt_ <= 0 || t <= last_t_) return Pose2{};
  const double k = static_cast<double>(t - last_t_) / static_cast<double>(velocity_dt_);
  Pose2 p{velocity_increment_.x * k, velocity_increment_.y * k, velocity_increment_.yaw * k};
  const double dt = static_cast<double>(t - last_t_) * 1e-9, limit = config_.max_speed * dt, d = std::hypot(p.x, p.y);
  if (d > limit && d > 0.0) {
    p.x *= limit / d;
    p.y *= limit / d;
  }
  return p;
}

void LaserOdometer::take_keyframe(const Pose2& pose, const Eigen::Matrix3d& covariance) {
  matcher_.set_reference(current_);
  keyframe_pose_ = pose;
  keyframe_cov_ = covariance;
  has_keyframe_ = true;
}

LaserOdometryResult LaserOdometer::process(const ScanView& scan, double roll, double pitch) {
  LaserOdometryResult out;
  out.t = scan.t;
  to_level_points(scan, config_.geometry, roll, pitch, current_, config_.first_beam, config_.last_beam);
  out.points = current_.count;
  out.pose = last_pose_;
  out.covariance = last_cov_;
  if (current_.count < config_.min_points) {
    out.reason = LaserReason::too_few_points;
    return out;
  }
  if (!has_keyframe_) {
    take_keyframe(last_pose_, last_cov_);
    last_t_ = scan.t;
    out.valid = true;  // the start pose, by definition
    out.reason = LaserReason::first_scan;
    out.new_keyframe = true;
    return out;
  }

  // Prediction: the last velocity again (constant velocity), relative to the keyframe.
  const Pose2 predicted = compose(last_pose_, predicted_increment(scan.t));
  const Pose2 guess = between(keyframe_pose_, predicted);
  const MatchResult m = matcher_.match(current_, guess);
  out.correspondences = m.correspondences;
  out.overlap = static_cast<double>(m.inliers) / current_.count;
  out.rms_residual = m.rms_residual;
  out.iterations = m.iterations;
  out.information_ratio = m.information_ratio;
  out.weakest_information = m.weakest_information;

  LaserReason reason = LaserReason::ok;
  const Pose2 off = between(guess, m.motion);
  if (out.overlap < config_.min_overlap) reason = LaserReason::no_overlap;
  else if (!m.converged) reason = LaserReason::not_converged;
  else if (m.rms_residual > config_.max_rms) reason = LaserReason::bad_residual;
  else if (std::hypot(off.x, off.y) > config_.max_jump_m || std::abs(off.yaw) > config_.max_jump_rad)
    reason = LaserReason::jump;
  const Pose2 pose = compose(keyframe_pose_, m.motion);
  const Pose2 increment = between(last_pose_, pose);
  const double dt = static_cast<double>(scan.t - last_t_) * 1e-9;
  if (reason == LaserReason::ok && config_.max_speed > 0.0 && dt > 0.0 &&
      std::hypot(increment.x, increment.y) > config_.max_speed * dt)
    reason = LaserReason::jump;  // faster than the vehicle flies: a wrong match

  if (reason != LaserReason::ok) {
    // No measurement. Start matching afresh from this scan at the predicted
    // pose, with the uncertainty of having coasted one scan.
    out.reason = reason;
    out.pose = predicted;
    Eigen::Matrix3d grown = last_cov_;
    grown.diagonal() += Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.02 * 0.02);
    out.covariance = grown;
    last_pose_ = predicted;
    last_cov_ = grown;
    last_t_ = scan.t;
    take_keyframe(predicted, grown);
    // The next increment is the match against this very scan: only its own
    // match covariance, none carried over from the old keyframe.
    last_match_cov_.setZero();
    out.new_keyframe = true;
    return out;
  }

  out.valid = true;
  out.reason = LaserReason::ok;
  out.pose = pose;
  out.covariance = compose_covariance(keyframe_pose_, keyframe_cov_, m.motion, m.covariance);
  out.degenerate = m.degenerate;
  if (m.degenerate) {
    const double c = std::cos(keyframe_pose_.yaw), s = std::sin(keyframe_pose_.yaw);
    out.unobservable_direction = Eigen::Vector2d(c * m.unobservable_direction.x() - s * m.unobservable_direction.y(),
                                                 s * m.unobservable_direction.x() + c * m.unobservable_direction.y());
  }
  out.increment = increment;
  out.increment_covariance =
      rotate_covariance(m.covariance + last_match_cov_, -(last_pose_.yaw - keyframe_pose_.yaw));

  velocity_increment_ = out.increment;
  velocity_dt_ = scan.t - last_t_;
  last_match_cov_ = m.covariance;
  last_pose_ = pose;
  last_cov_ = out.covariance;
  last_t_ = scan.t;

  // A new keyframe once the vehicle has moved on or overlap is falling.
  if (std::hypot(m.motion.x, m.motion.y) > config_.keyframe_distance ||
      std::abs(m.motion.yaw) > config_.keyframe_angle || out.overlap < config_.keyframe_overlap) {
    take_keyframe(pose, out.covariance);
    last_match_cov_.setZero();
    out.new_keyframe = true;
  }
  return out;
}

}  // namespace estimation::laser
