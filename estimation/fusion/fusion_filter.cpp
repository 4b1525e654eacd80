#include "estimation/fusion/fusion_filter.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "hal/kit/angles.hpp"

namespace estimation::fusion {
namespace {

constexpr double kGravity = 9.81;

double seconds(TimeNs dt) { return static_cast<double>(dt) * 1e-9; }

// Specific force rotated into the heading frame (roll and pitch removed).
Eigen::Vector3d level_specific_force(const ImuInput& imu, double roll, double pitch) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  Eigen::Matrix3d R;  // Ry(pitch) * Rx(roll)
  R << cp, sp * sr, sp * cr,  //
      0.0, cr, -sr,           //
      -sp, cp * sr, cp * cr;
  return R * imu.accel;
}

// Heading rate from body rates (ZYX Euler kinematics).
double yaw_rate(const ImuInput& imu, double roll, double pitch) {
  const double cp = std::cos(pitch);
  const double c = std::abs(cp) < 1e-3 ? std::copysign(1e-3, cp) : cp;
  return (std::sin(roll) * imu.gyro.y() + std::cos(roll) * imu.gyro.z()) / c;
}

}  // namespace

using hal::kit::wrap_angle;

FusionFilter::FusionFilter(FilterNoise noise) : noise_(noise) {}

void FusionFilter::initialise(TimeNs t, const Eigen::Vector3d& position, double yaw, const FilterInitial& s,
                              const Eigen::Vector3d& velocity) {
  t_ = t;
  x_.setZero();
  x_.segment<3>(kP) = position;
  x_.segment<3>(kV) = velocity;
  x_(kYaw) = wrap_angle(yaw);
  P_.setZero();
  P_.block<3, 3>(kP, kP).diagonal().setConstant(s.position_sigma * s.position_sigma);
  if (s.height_sigma >= 0.0) P_(kP + 2, kP + 2) = s.height_sigma * s.height_sigma;
  P_.block<3, 3>(kV, kV).diagonal().setConstant(s.velocity_sigma * s.velocity_sigma);
  P_(kYaw, kYaw) = s.yaw_sigma * s.yaw_sigma;
  P_.block<3, 3>(kBa, kBa).diagonal().setConstant(s.accel_bias_sigma * s.accel_bias_sigma);
  P_(kBaro, kBaro) = s.baro_bias_sigma * s.baro_bias_sigma;
  P_(kGyroScale, kGyroScale) = s.gyro_scale_sigma * s.gyro_scale_sigma;
  P_(kGyroBias, kGyroBias) = s.gyro_bias_sigma * s.gyro_bias_sigma;
  initialised_ = true;
  for (int k = 0; k < kClones; ++k) take_clone(k);
}

void FusionFilter::propagate_mean(Vector& x, double dt, const ImuInput* imu, double roll, double pitch) {
  if (dt <= 0.0) return;
  if (imu == nullptr) {
    x.segment<3>(kP) += x.segment<3>(kV) * dt;
    return;
  }
  const double psi = x(kYaw);
  const double c = std::cos(psi), s = std::sin(psi);
  const Eigen::Vector3d ah = level_specific_force(*imu, roll, pitch) - x.segment<3>(kBa);
  const Eigen::Vector3d a(c * ah.x() - s * ah.y(), s * ah.x() + c * ah.y(), ah.z() - kGravity);
  x.segment<3>(kP) += x.segment<3>(kV) * dt + 0.5 * a * dt * dt;
  x.segment<3>(kV) += a * dt;
  x(kYaw) = wrap_angle(psi + ((1.0 + x(kGyroScale)) * yaw_rate(*imu, roll, pitch) - x(kGyroBias)) * dt);
}

void FusionFilter::predict(TimeNs t, const ImuInput* imu, double roll, double pitch) {
  if (!initialised_ || t <= t_) return;
  const double dt = seconds(t - t_);
  // F differs from the identity only in the rows of p, v and yaw (0..6):
  // those rows are all that is stored, and P = F P F^T is formed from them.
  constexpr int kRows = kYaw + 1;
  Eigen::Matrix<double, kRows, kN> F = Eigen::Matrix<double, kRows, kN>::Identity();
  F.block<3, 3>(kP, kV).diagonal().setConstant(dt);
  double qa = noise_.accel_sigma_no_imu * noise_.accel_sigma_no_imu;
  double qyaw = noise_.yaw_rate_sigma_no_imu * noise_.yaw_rate_sigma_no_imu;
  if (imu != nullptr) {
    const double psi = x_(kYaw);
    const double c = std::cos(psi), s = std::sin(psi);
    const Eigen::Vector3d ah = level_specific_force(*imu, roll, pitch) - x_.segment<3>(kBa);
    // d(Rz(psi) ah)/dpsi, and d/d(b_a) = -Rz(psi).
    const Eigen::Vector2d dpsi(-s * ah.x() - c * ah.y(), c * ah.x() - s * ah.y());
    Eigen::Matrix3d Rz;
    Rz << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
    if (heading_reference_) {
      F.block<2, 1>(kV, kYaw) = dpsi * dt;
      F.block<2, 1>(kP, kYaw) = 0.5 * dpsi * dt * dt;
    }
    F.block<3, 3>(kV, kBa) = -Rz * dt;
    F.block<3, 3>(kP, kBa) = -0.5 * Rz * dt * dt;
    F(kYaw, kGyroScale) = yaw_rate(*imu, roll, pitch) * dt;
    F(kYaw, kGyroBias) = -dt;
    qa = noise_.accel_sigma * noise_.accel_sigma;
    qyaw = noise_.gyro_sigma * noise_.gyro_sigma;
  }
  propagate_mean(x_, dt, imu, roll, pitch);
  Matrix A = P_;
  A.topRows<kRows>().noalias() = F * P_;  // F P
  P_ = A;
  P_.leftCols<kRows>().noalias() = A * F.transpose();  // (F P) F^T
  // White acceleration on p and v (the exact discretisation), white rate on yaw.
  for (int i = 0; i < 3; ++i) {
    P_(kP + i, kP + i) += qa * dt * dt * dt / 3.0;
    P_(kP + i, kV + i) += qa * dt * dt / 2.0;
    P_(kV + i, kP + i) += qa * dt * dt / 2.0;
    P_(kV + i, kV + i) += qa * dt;
    P_(kBa + i, kBa + i) += noise_.accel_bias_walk * noise_.accel_bias_walk * dt;
  }
  P_(kYaw, kYaw) += qyaw * dt;
  P_(kBaro, kBaro) += noise_.baro_bias_walk * noise_.baro_bias_walk * dt;
  P_(kGyroScale, kGyroScale) += noise_.gyro_scale_walk * noise_.gyro_scale_walk * dt;
  P_(kGyroBias, kGyroBias) += noise_.gyro_bias_walk * noise_.gyro_bias_walk * dt;
  P_ = 0.5 * (P_ + P_.transpose());
  t_ = t;
}

template <int M>
UpdateResult FusionFilter::update(const Eigen::Matrix<double, M, 1>& y, const Eigen::Matrix<double, M, kN>& H,
                                  const Eigen::Matrix<double, M, M>& R, double gate, bool apply) {
  UpdateResult r;
  if (!initialised_ || !y.allFinite() || !R.allFinite()) return r;
  const Eigen::Matrix<double, kN, M> PHt = P_ * H.transpose();
  const Eigen::Matrix<double, M, M> S = H * PHt + R;
  const Eigen::Matrix<double, M, M> Sinv = S.inverse();
  r.nis = y.dot(Sinv * y);
  r.passed = std::isfinite(r.nis) && r.nis <= gate;
  if (!r.passed || !apply) return r;
  const Eigen::Matrix<double, kN, M> K = PHt * Sinv;
  const Eigen::Vector3d p0 = x_.segment<3>(kP);
  x_ += K * y;
  x_(kYaw) = wrap_angle(x_(kYaw));
  for (int k = 0; k < kClones; ++k) x_(kClone0 + 3 * k + 2) = wrap_angle(x_(kClone0 + 3 * k + 2));
  // P - K S K^T (= P - K H P), kept symmetric; cheaper than the Joseph form
  // on the Atom and as good here, since the gain is the optimal one.
  P_.noalias() -= K * PHt.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  r.applied = true;
  r.position_change = x_.segment<3>(kP) - p0;
  return r;
}

UpdateResult FusionFilter::update_height(double height, double sigma, double gate, bool apply, int floor) {
  const bool on_level = floor >= 0 && floor < kFloors;
  Eigen::Matrix<double, 1, 1> y(height - x_(kP + 2) + (on_level ? x_(kFloor0 + floor) : 0.0));
  Eigen::Matrix<double, 1, kN> H = Eigen::Matrix<double, 1, kN>::Zero();
  H(0, kP + 2) = 1.0;
  if (on_level) H(0, kFloor0 + floor) = -1.0;
  Eigen::Matrix<double, 1, 1> R(sigma * sigma);
  return update<1>(y, H, R, gate, apply);
}

UpdateResult FusionFilter::update_baro(double height, double sigma, double gate, bool apply) {
  Eigen::Matrix<double, 1, 1> y(height - x_(kP + 2) - x_(kBaro));
  Eigen::Matrix<double, 1, kN> H = Eigen::Matrix<double, 1, kN>::Zero();
  H(0, kP + 2) = 1.0;
  H(0, kBaro) = 1.0;
  Eigen::Matrix<double, 1, 1> R(sigma * sigma);
  return update<1>(y, H, R, gate, apply);
}

UpdateResult FusionFilter::update_position(const Eigen::Vector3d& p, double sigma, double gate, bool apply) {
  const Eigen::Vector3d y = p - x_.segment<3>(kP);
  Eigen::Matrix<double, 3, kN> H = Eigen::Matrix<double, 3, kN>::Zero();
  H.block<3, 3>(0, kP).setIdentity();
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * (sigma * sigma);
  return update<3>(y, H, R, gate, apply);
}

UpdateResult FusionFilter::update_increment(int clone, const OdometryInput& in, double gate, bool apply) {
  const int ci = kClone0 + 3 * clone;
  const double cpsi = x_(ci + 2);
  const double c = std::cos(cpsi), s = std::sin(cpsi);
  const double ex = x_(kP) - x_(ci), ey = x_(kP + 1) - x_(ci + 1);
  const double px = c * ex + s * ey, py = -s * ex + c * ey;
  const Eigen::Vector3d y(in.dx - px, in.dy - py, wrap_angle(in.dyaw - wrap_angle(x_(kYaw) - cpsi)));
  Eigen::Matrix<double, 3, kN> H = Eigen::Matrix<double, 3, kN>::Zero();
  H(0, kP) = c;
  H(0, kP + 1) = s;
  H(0, ci) = -c;
  H(0, ci + 1) = -s;
  // The clone's heading rotates the translation; without an absolute
  // reference that rotation is not something the translation can correct.
  H(0, ci + 2) = heading_reference_ ? py : 0.0;
  H(1, kP) = -s;
  H(1, kP + 1) = c;
  H(1, ci) = s;
  H(1, ci + 1) = -c;
  H(1, ci + 2) = heading_reference_ ? -px : 0.0;
  H(2, kYaw) = 1.0;
  H(2, ci + 2) = -1.0;
  const Eigen::Matrix3d R = 0.5 * (in.covariance + in.covariance.transpose());
  // (The largest eigenvalue of a covariance is at most its trace.)
  if (!R.allFinite() || R.trace() < kUnmeasuredVariance) return update<3>(y, H, R, gate, apply);
  // Only the measured directions: the eigenvectors of R with small variance.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(R);
  const Eigen::Vector3d var = eig.eigenvalues();  // ascending
  const Eigen::Matrix3d& U = eig.eigenvectors();
  if (var(1) >= kUnmeasuredVariance) {  // one direction measured (or none)
    if (var(0) >= kUnmeasuredVariance) {  // nothing measured: nothing to test or fuse
      UpdateResult none;
      none.passed = true;
      none.nis = std::numeric_limits<double>::quiet_NaN();
      return none;
    }
    const Eigen::Vector3d u = U.col(0);
    const Eigen::Matrix<double, 1, 1> y1(u.dot(y));
    const Eigen::Matrix<double, 1, kN> H1 = u.transpose() * H;
    const Eigen::Matrix<double, 1, 1> R1(var(0));
    return update<1>(y1, H1, R1, gate, apply);
  }
  const Eigen::Matrix<double, 3, 2> U2 = U.leftCols<2>();
  const Eigen::Vector2d y2 = U2.transpose() * y;
  const Eigen::Matrix<double, 2, kN> H2 = U2.transpose() * H;
  const Eigen::Matrix2d R2 = var.head<2>().asDiagonal();
  return update<2>(y2, H2, R2, gate, apply);
}

void FusionFilter::take_clone(int clone) {
  const int ci = kClone0 + 3 * clone;
  constexpr int src[3] = {kP, kP + 1, kYaw};
  for (int i = 0; i < 3; ++i) x_(ci + i) = x_(src[i]);
  for (int i = 0; i < 3; ++i) P_.row(ci + i) = P_.row(src[i]);
  for (int i = 0; i < 3; ++i) P_.col(ci + i) = P_.col(src[i]);
}

void FusionFilter::reset_position(const Eigen::Vector3d& p, double sigma) {
  const Eigen::Vector3d delta = p - x_.segment<3>(kP);
  x_.segment<3>(kP) = p;
  // The odometers' clones move with the position, so the next increments
  // are measured from the new anchor.
  for (int k = 0; k < kClones; ++k) x_.segment<2>(kClone0 + 3 * k) += delta.head<2>();
  for (int i = 0; i < 3; ++i) {
    P_.row(kP + i).setZero();
    P_.col(kP + i).setZero();
    P_(kP + i, kP + i) = sigma * sigma;
  }
}

void FusionFilter::set_floor_level(int floor, double height, double sigma) {
  if (floor < 0 || floor >= kFloors) return;
  const int f = kFloor0 + floor, z = kP + 2;
  x_(f) = x_(z) - height;
  P_.row(f) = P_.row(z);
  P_.col(f) = P_.col(z);
  P_(f, f) = P_(z, z) + sigma * sigma;
}

void FusionFilter::clear_floor_level(int floor) {
  if (floor < 0 || floor >= kFloors) return;
  const int f = kFloor0 + floor;
  x_(f) = 0.0;
  P_.row(f).setZero();
  P_.col(f).setZero();
}

void FusionFilter::reset_height(double z, double sigma) {
  const double delta = z - x_(kP + 2);
  x_(kP + 2) = z;
  x_(kBaro) -= delta;
  P_.row(kP + 2).setZero();
  P_.col(kP + 2).setZero();
  P_(kP + 2, kP + 2) = sigma * sigma;
}

}  // namespace estimation::fusion
