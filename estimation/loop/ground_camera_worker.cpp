#include "estimation/loop/ground_camera_worker.hpp"

#include <cmath>

namespace estimation::loop {
namespace {

double lerp(double a, double b, double s) { return a + s * (b - a); }


}  // namespace

GroundCameraWorker::GroundCameraWorker(const vo::CameraModel& camera, const Eigen::Isometry3d& T_BS,
                                       const vo::OdometerConfig& config, hal::SpscRing<fusion::OdometryInput>& out)
    : odometer_(camera, T_BS, config), out_(out) {}

void GroundCameraWorker::take_inputs() {
  fusion::AttitudeInput a;
  while (attitude_in_.try_pop(a)) attitude_.push(a);
  fusion::ImuInput m;
  while (imu_in_.try_pop(m)) imu_.push(m);
  fusion::HeightInput h;
  while (height_in_.try_pop(h))
    if (h.valid) height_.push(h);
}

GroundCameraWorker::Result GroundCameraWorker::process(const CameraFrame& f) {
  take_inputs();
  if (attitude_.count == 0 || attitude_.at(attitude_.count - 1).t < f.t) {
    // The autopilot's attitude for this exposure has not come yet (it will,
    // within a period or two); wait, unless the attitude stream has stopped.
    if (attitude_.count > 0 && f.t - attitude_.at(attitude_.count - 1).t > kMaxAttitudeGap) {
      ++counters_.frames;
      ++counters_.dropped_no_attitude;
      prev_frame_t_ = -1;
      return Result::dropped;
    }
    ++counters_.waited;
    return Result::waiting;
  }
  ++counters_.frames;
  // Attitude and height at the exposure time.
  std::size_t hi = 0;
  while (hi < attitude_.count && attitude_.at(hi).t < f.t) ++hi;
  if (hi == 0 || height_.count == 0) {  // the frame is older than every attitude kept, or no height yet
    ++counters_.dropped_no_attitude;
    prev_frame_t_ = -1;
    return Result::dropped;
  }
  const fusion::AttitudeInput& a0 = attitude_.at(hi - 1);
  const fusion::AttitudeInput& a1 = attitude_.at(hi);
  const double s = a1.t > a0.t ? static_cast<double>(f.t - a0.t) / static_cast<double>(a1.t - a0.t) : 0.0;
  vo::FrameInput in;
  in.t = f.t;
  in.image = f.image;
  in.roll = lerp(a0.roll, a1.roll, s);
  in.pitch = lerp(a0.pitch, a1.pitch, s);
  // Onboard mode: the autopilot's yaw is not fed (a compass in a steel hold).
  // Height: the latest fused height at or before the frame (it changes slowly).
  in.height = height_.at(height_.count - 1).height;
  for (std::size_t i = height_.count; i-- > 0;) {
    if (height_.at(i).t <= f.t) {
      in.height = height_.at(i).height;
      break;
    }
  }
  // Gyro rotation since the previous frame, rates held over each sample.
  if (prev_frame_t_ >= 0 && imu_.count > 1 && imu_.at(0).t <= prev_frame_t_) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    TimeNs t = prev_frame_t_;
    for (std::size_t i = 0; i < imu_.count && t < f.t; ++i) {
      const fusion::ImuInput& m = imu_.at(i);
      const TimeNs next = i + 1 < imu_.count ? std::min(imu_.at(i + 1).t, f.t) : f.t;
      if (next <= t) continue;
      const double dt = static_cast<double>(next - t) * 1e-9;
      const Eigen::Vector3d w = m.gyro * dt;
      const double angle = w.norm();
      if (angle > 0.0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
      t = next;
    }
    in.gyro_delta = q.normalized();
  }
  const vo::OdometerOutput o = odometer_.process(in);
  prev_frame_t_ = f.t;
  ++counters_.processed;
  if (o.valid) ++counters_.valid;
  if (!out_.try_push(convert_.convert(o))) ++counters_.output_full;
  return Result::processed;
}

}  // namespace estimation::loop
