#include "tests/estimation/vo/odometer_sequence.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <opencv2/core.hpp>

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

std::vector<SequenceFrame> turn_on_the_spot_flight(int turns, double turn, int lead, double drift,
                                                   double rate_hz) {
  // The yaw rate and the forward speed as functions of time, integrated at
  // 1 kHz; the attitude's other angles and the height are closed-form.
  constexpr double kRate = 0.4, kRamp = 0.25, kSpeed = 0.25, kH = 1e-3;
  const double t_lead = lead / rate_hz;
  const double t_turn = std::abs(turn) / kRate + kRamp;  // ramps of kRamp in and out
  const double t_total = turns * (t_lead + t_turn) + t_lead;
  auto profile = [&](double t, double& yaw_rate, double& speed) {
    const double period = t_lead + t_turn;
    const double u = t - std::floor(t / period) * period;
    if (t >= turns * period || u < t_lead) {
      yaw_rate = 0.0;
      speed = kSpeed;
      return;
    }
    const double v = u - t_lead;
    const double ramp = std::clamp(std::min(v, t_turn - v) / kRamp, 0.0, 1.0);
    yaw_rate = std::copysign(kRate, turn) * ramp;
    speed = drift + (kSpeed - drift) * (1.0 - ramp);
  };
  auto tilt = [](double t, BodyPose& p) {
    p.roll = 0.03 * std::sin(1.3 * t);
    p.pitch = 0.025 * std::cos(1.1 * t);
    p.height = 1.0 + 0.05 * std::sin(0.5 * t);
  };
  const int n_fine = static_cast<int>(std::ceil((t_total + 0.1) / kH)) + 2;
  std::vector<BodyPose> fine(static_cast<std::size_t>(n_fine));
  BodyPose p;
  for (int i = 0; i < n_fine; ++i) {
    const double t = i * kH;
    tilt(t, p);
    fine[static_cast<std::size_t>(i)] = p;
    double w = 0.0, v = 0.0;
    profile(t + 0.5 * kH, w, v);
    const double yaw_mid = p.yaw + 0.5 * kH * w;
    p.x += kH * v * std::cos(yaw_mid);
    p.y += kH * v * std::sin(yaw_mid);
    p.yaw += kH * w;
  }
  auto at = [&](double t) {
    const double s = t / kH;
    const int i = std::clamp(static_cast<int>(s), 0, n_fine - 2);
    const double a = s - i;
    const BodyPose& p0 = fine[static_cast<std::size_t>(i)];
    const BodyPose& p1 = fine[static_cast<std::size_t>(i + 1)];
    BodyPose q;
    q.x = p0.x + a * (p1.x - p0.x);
    q.y = p0.y + a * (p1.y - p0.y);
    q.yaw = p0.yaw + a * (p1.yaw - p0.yaw);
    tilt(t, q);
    return q;
  };
  std::vector<SequenceFrame> seq;
  const int frames = static_cast<int>(t_total * rate_hz) + 1;
  for (int k = 0; k < frames; ++k) {
    const double t = k / rate_hz;
    SequenceFrame f;
    f.t = hal::from_seconds(t) + 1'000'000'000;
    f.truth = at(t);
    const double h = 2e-3;
    const BodyPose a = at(std::max(t - h, 0.0)), b = at(t + h);
    const Eigen::AngleAxisd d(rotation_rpy(a.roll, a.pitch, a.yaw).transpose() *
                              rotation_rpy(b.roll, b.pitch, b.yaw));
    f.gyro_rate = d.axis() * d.angle() / (t + h - std::max(t - h, 0.0));
    seq.push_back(f);
  }
  return seq;
}

bool turning(const std::vector<SequenceFrame>& seq, std::size_t k) {
  if (k == 0 || k >= seq.size()) return false;
  const double dt = hal::to_seconds(seq[k].t - seq[k - 1].t);
  return std::abs(seq[k].truth.yaw - seq[k - 1].truth.yaw) > 0.2 * dt;
}

std::vector<Eigen::Vector2d> attitude_error_walk(std::size_t frames, double rate_hz,
                                                 Eigen::Vector2d bias, double walk,
                                                 std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<Eigen::Vector2d> e(frames);
  Eigen::Vector2d x = bias;
  const double s = walk / std::sqrt(rate_hz);
  for (std::size_t k = 0; k < frames; ++k) {
    e[k] = x;
    x += Eigen::Vector2d(n01(rng), n01(rng)) * s;
  }
  return e;
}

std::function<void(int, cv::Mat&)> poor_camera(double flicker, double noise, std::uint64_t seed) {
  return [=](int k, cv::Mat& img) {
    cv::RNG rng(seed * 7919u + static_cast<std::uint64_t>(k));
    const double gain = 1.0 + flicker * rng.gaussian(1.0);
    cv::Mat f;
    img.convertTo(f, CV_32F, gain);
    cv::Mat n(img.size(), CV_32F);
    rng.fill(n, cv::RNG::NORMAL, 0.0, noise);
    f += n;
    f.convertTo(img, CV_8U);  // rounds and saturates
  };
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
    if (k < opt.attitude_error.size()) {
      in.roll += opt.attitude_error[k].x();
      in.pitch += opt.attitude_error[k].y();
    }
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
