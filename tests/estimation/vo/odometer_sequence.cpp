#include "tests/estimation/vo/odometer_sequence.hpp"

#include <cmath>
#include <numbers>

#include "estimation/vo/floor_geometry.hpp"

namespace estimation::vo::testing {

namespace {
BodyPose pose_at(double t, double speed) {
  BodyPose p;
  p.x = speed * t + 0.05 * std::sin(2.0 * t);
  p.y = 0.12 * std::sin(0.8 * t);
  p.height = 1.0 + 0.1 * std::sin(0.5 * t);
  p.roll = 0.04 * std::sin(1.3 * t);
  p.pitch = 0.03 * std::cos(1.1 * t);
  p.yaw = 0.3 * std::sin(0.6 * t) + 0.1 * t;
  return p;
}

// Body angular rate from the attitude's time derivative (numerical, central).
Eigen::Vector3d body_rate(double t, double speed) {
  const double h = 1e-5;
  const BodyPose a = pose_at(t - h, speed), b = pose_at(t + h, speed);
  const Eigen::Matrix3d Ra = rotation_rpy(a.roll, a.pitch, a.yaw);
  const Eigen::Matrix3d Rb = rotation_rpy(b.roll, b.pitch, b.yaw);
  const Eigen::AngleAxisd d(Ra.transpose() * Rb);
  return d.axis() * d.angle() / (2.0 * h);
}
}  // namespace

std::vector<SequenceFrame> smooth_flight(int frames, double rate_hz, double speed) {
  std::vector<SequenceFrame> seq;
  for (int k = 0; k < frames; ++k) {
    const double t = k / rate_hz;
    SequenceFrame f;
    f.t = hal::from_seconds(t) + 1'000'000'000;
    f.truth = pose_at(t, speed);
    f.gyro_rate = body_rate(t, speed);
    seq.push_back(f);
  }
  return seq;
}

RunResult run_sequence(const CameraModel& cam, const Eigen::Isometry3d& T_BS,
                       FloorRenderer& renderer, const std::vector<SequenceFrame>& seq,
                       const OdometerConfig& cfg, const RunOptions& opt) {
  GroundPlaneOdometer odo(cam, T_BS, cfg);
  odo.reset({seq.front().truth.x, seq.front().truth.y, seq.front().truth.yaw});
  RunResult r;
  cv::Mat img;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const SequenceFrame& s = seq[k];
    renderer.render(s.truth, img);
    cv::Mat fed = img;
    if (opt.tamper) {
      fed = img.clone();
      opt.tamper(static_cast<int>(k), fed);
    }
    FrameInput in;
    in.t = s.t;
    in.image = fed;
    in.roll = s.truth.roll + opt.roll_bias;
    in.pitch = s.truth.pitch + opt.pitch_bias;
    in.height = s.truth.height;
    if (opt.feed_yaw) in.yaw = s.truth.yaw;
    if (opt.feed_gyro) {
      Eigen::Vector3d w = s.gyro_rate * opt.gyro_scale;
      w.z() += opt.gyro_bias_z;
      in.gyro_rate = w;
    }
    const OdometerOutput o = odo.process(in);
    r.out.push_back(o);
    r.valid += o.valid ? 1 : 0;
    const double e = std::hypot(o.x - s.truth.x, o.y - s.truth.y);
    r.max_pos_err = std::max(r.max_pos_err, e);
    if (k > 0)
      r.path_length += std::hypot(s.truth.x - seq[k - 1].truth.x, s.truth.y - seq[k - 1].truth.y);
  }
  const OdometerOutput& last = r.out.back();
  r.final_pos_err = std::hypot(last.x - seq.back().truth.x, last.y - seq.back().truth.y);
  double dy = last.yaw - seq.back().truth.yaw;
  while (dy > std::numbers::pi) dy -= 2.0 * std::numbers::pi;
  while (dy < -std::numbers::pi) dy += 2.0 * std::numbers::pi;
  r.final_yaw_err = std::abs(dy);
  return r;
}

}  // namespace estimation::vo::testing
