#include "hal/replay/interpolation.hpp"

namespace hal::replay {

using kit::interpolate_angle;

std::optional<AttitudeSample> attitude_at(const std::vector<AttitudeSample>& s, TimeNs t, TimeNs max_gap) {
  const auto b = bracket(s, t, max_gap);
  if (!b) return std::nullopt;
  const AttitudeSample& a = s[b->i];
  const AttitudeSample& c = b->i + 1 < s.size() ? s[b->i + 1] : a;
  return AttitudeSample{t, interpolate_angle(a.roll, c.roll, b->s), interpolate_angle(a.pitch, c.pitch, b->s),
                        interpolate_angle(a.yaw, c.yaw, b->s)};
}

std::optional<double> height_at(const std::vector<HeightSample>& s, TimeNs t, TimeNs max_gap) {
  const auto b = bracket(s, t, max_gap);
  if (!b) return std::nullopt;
  const double h0 = s[b->i].height;
  const double h1 = b->i + 1 < s.size() ? s[b->i + 1].height : h0;
  return h0 + b->s * (h1 - h0);
}

std::optional<PoseSample> pose_at(const std::vector<PoseSample>& s, TimeNs t, TimeNs max_gap) {
  const auto b = bracket(s, t, max_gap);
  if (!b) return std::nullopt;
  const PoseSample& a = s[b->i];
  const PoseSample& c = b->i + 1 < s.size() ? s[b->i + 1] : a;
  PoseSample out;
  out.t = t;
  out.p = a.p + b->s * (c.p - a.p);
  out.q = a.q.slerp(b->s, c.q).normalized();
  return out;
}

Eigen::Vector3d rpy_from_quaternion(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = cos p sin r, R(2,2) = cos p cos r, R(1,0) = sin y cos p.
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Quaterniond quaternion_from_rpy(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

std::vector<ImuSample> imu_between(const std::vector<ImuSample>& imu, TimeNs t0, TimeNs t1) {
  auto lo = std::upper_bound(imu.begin(), imu.end(), t0, [](TimeNs v, const ImuSample& x) { return v < x.t; });
  auto hi = std::upper_bound(imu.begin(), imu.end(), t1, [](TimeNs v, const ImuSample& x) { return v < x.t; });
  return {lo, hi};
}

}  // namespace hal::replay
