#pragma once
// The fusion's extended Kalman filter: a strapdown prediction on the
// autopilot's attitude and the IMU's specific force, corrected by heights,
// absolute position fixes and odometry increments.
//
// State (19):
//   p (3)        position of the body origin in W [m]
//   v (3)        velocity in W [m/s]
//   yaw (1)      heading [rad]; roll and pitch are the autopilot's, not estimated
//   b_a (3)      accelerometer offset in the heading frame (level, x along the
//                heading) [m/s^2]: it absorbs the autopilot's tilt error too,
//                which is why it lives in the heading frame and not the body frame
//   b_baro (1)   offset of the pressure height from the height above the floor [m]
//   s_gyro (1)   scale error of the heading rate the gyro gives: true = (1 + s) measured
//                (the real sFly gyro reads 6.6 % low over a full turn); the odometers'
//                yaw increments make it observable while the vehicle turns
//   b_gyro (1)   offset of that heading rate [rad/s]: without it a gyro offset
//                turns into heading drift whenever the odometers are weak
//   clone_k (3)  x, y, yaw at odometer k's previous output (stochastic cloning),
//                one clone each for the ground camera and the laser
//   floor_j (1)  the level of what is under floor-seeing source j (0: mirror
//                heights, 1: rangefinder) above the floor the height is
//                measured from: 0 and certain over the floor; over a plate
//                it is set at the step from the height and the reading (a
//                clone of z minus the reading), so the readings over it
//                measure the height's change since the step and cannot pull
//                the height by the step's own error
//
// Odometry increments are relative measurements between the clone and the
// present state, so an odometer that drifts or restarts never pulls the
// position back to its own world frame: dropping or re-admitting one cannot
// make the estimate jump.
//
// The heading is observable only against an absolute position (the
// tracker): body-frame motion (the odometers' increments, the IMU's
// acceleration) compared with world-frame motion. Without one, every source
// is relative and the heading is not observable, but the linearised model
// still lets it be corrected through the translation: a position or
// velocity mismatch between the IMU's prediction and an odometer's
// increment (the accelerometer offset's walk, the autopilot's tilt error)
// reads as a rotation and is put into the yaw, which then swings by a degree
// or more while the odometer's own yaw stays within a quarter of one
// (docs/fusion.md, issue 17 part 2). So, while the heading has no absolute
// reference (set_heading_reference(false)), the yaw's coupling to the
// translation is left out: the prediction does not correlate the velocity
// with the yaw through the acceleration, and an increment's translation
// does not correct the yaw through its clone's heading. The yaw then
// follows the gyro between increments and each increment's own dyaw.
//
// Every update is gated by its normalised innovation squared (NIS); a caller
// can test a measurement without applying it (to watch a source that is out).
// Fixed-size matrices only: nothing allocates.
#include <Eigen/Core>

#include "estimation/fusion/fusion_types.hpp"

namespace estimation::fusion {

struct FilterNoise {
  double accel_sigma = 0.1;          // [m/s^2 / sqrt(Hz)] white acceleration noise
  double accel_sigma_no_imu = 3.0;   // ... when predicting without IMU (constant velocity)
  double gyro_sigma = 0.02;          // [rad/s / sqrt(Hz)]
  double yaw_rate_sigma_no_imu = 0.5;  // [rad/s / sqrt(Hz)] without IMU
  // The accelerometer offset (heading frame) absorbs the autopilot's roll and
  // pitch error, so it walks as that error does: the real sFly log's changes
  // by 0.9 degrees rms in 1 s (docs/vo.md), g * 0.9 deg = 0.15 m/s^2 a
  // sqrt(s). With 0.02 the filter explained the velocity errors through the
  // heading instead (fused heading off by 2-4 degrees without the tracker;
  // docs/fusion.md).
  double accel_bias_walk = 0.15;     // [m/s^2 / sqrt(s)]
  double baro_bias_walk = 0.02;      // [m / sqrt(s)]
  // Estimated (walk 0.001, initial sigma 0.1, FilterInitial) since the yaw is
  // no longer corrected through the translation without the tracker (issue
  // 17.2): the scale is then learnt from the odometers' yaw increments alone,
  // and the camera-only yaw on DS1-DS4 goes from 0.25 / 0.15 / 0.49 / 0.11 to
  // 0.24 / 0.13 / 0.45 / 0.09 degrees (DS1's real gyro reads 6.6 % low; the
  // published yaw is the gyro's over the fusion's 150 ms lag). Before that
  // change the scale absorbed the heading's pull from the translation, and
  // estimating it made DS2-DS4 worse; it was off (0).
  double gyro_scale_walk = 0.001;    // [1 / sqrt(s)]
  double gyro_bias_walk = 0.0002;    // [rad/s / sqrt(s)]
};

struct FilterInitial {
  double position_sigma = 0.05;  // [m]
  double height_sigma = -1.0;    // [m] of z; negative: position_sigma
  double velocity_sigma = 0.2;   // [m/s]
  double yaw_sigma = 0.05;       // [rad]
  double accel_bias_sigma = 0.4; // [m/s^2]
  double baro_bias_sigma = 5.0;  // [m]
  double gyro_scale_sigma = 0.1; // [1]; 0: the scale is not estimated (see FilterNoise)
  double gyro_bias_sigma = 0.01; // [rad/s]
};

// What an update did.
struct UpdateResult {
  double nis = 0.0;       // normalised innovation squared
  bool passed = false;    // nis within the gate
  bool applied = false;   // the state was corrected
  Eigen::Vector3d position_change = Eigen::Vector3d::Zero();
};

class FusionFilter {
 public:
  static constexpr int kN = 21;
  enum Index : int {
    kP = 0, kV = 3, kYaw = 6, kBa = 7, kBaro = 10, kGyroScale = 11, kGyroBias = 12, kClone0 = 13, kFloor0 = 19,
  };
  static constexpr int kFloors = 2;  // 0: mirror heights, 1: rangefinder
  using Vector = Eigen::Matrix<double, kN, 1>;
  using Matrix = Eigen::Matrix<double, kN, kN>;
  static constexpr int kClones = 2;  // 0: ground camera, 1: laser

  explicit FusionFilter(FilterNoise noise = {});

  void initialise(TimeNs t, const Eigen::Vector3d& position, double yaw, const FilterInitial& sigma,
                  const Eigen::Vector3d& velocity = Eigen::Vector3d::Zero());
  bool initialised() const noexcept { return initialised_; }

  // Whether an absolute horizontal source holds the heading (see the class
  // comment). True unless set (the filter alone does not know its sources;
  // FusionCore sets it to whether the tracker is active).
  void set_heading_reference(bool on) noexcept { heading_reference_ = on; }
  bool heading_reference() const noexcept { return heading_reference_; }

  // Moves the filter to t >= time(). With `imu` the specific force and gyro
  // rates of the interval (held from its start) drive it, with roll and pitch
  // of the interval; without, velocity and heading are held and the process
  // noise is that of a constant-velocity model.
  void predict(TimeNs t, const ImuInput* imu, double roll, double pitch);

  // Measurements. `apply` false: only the innovation test is run.
  // A floor-seeing height: z minus floor level `floor` (-1: none, the floor itself).
  UpdateResult update_height(double height, double sigma, double gate, bool apply, int floor = -1);
  // The floor under source `floor` stepped: its level becomes z - height
  // (correlated with z as a clone is), with the reading's sigma.
  void set_floor_level(int floor, double height, double sigma);
  // Back over the floor: level 0, certain, uncorrelated.
  void clear_floor_level(int floor);
  double floor_level(int floor) const { return x_(kFloor0 + floor); }
  UpdateResult update_baro(double height, double sigma, double gate, bool apply);
  UpdateResult update_position(const Eigen::Vector3d& p, double sigma, double gate, bool apply);
  // An odometry increment since clone k (see the class comment); the clone
  // must have been taken at the increment's start. A direction of (dx, dy,
  // dyaw) whose variance is kUnmeasuredVariance or more is one the odometer
  // says it did not measure (the laser along a featureless wall reports
  // 100 m^2 there): the update is made only in the other directions (the
  // increment projected onto them), so nothing it says along that
  // direction moves the estimate, however uncertain the estimate is, and
  // the innovation test has that many fewer degrees of freedom.
  static constexpr double kUnmeasuredVariance = 1.0;  // [m^2 or rad^2]
  UpdateResult update_increment(int clone, const OdometryInput& in, double gate, bool apply);
  // Copies the present x, y, yaw into clone k (the start of the next increment).
  void take_clone(int clone);

  // Moves the position to p (a re-anchoring): the covariance of p is set to
  // sigma; correlations with position are dropped.
  void reset_position(const Eigen::Vector3d& p, double sigma);
  // Moves the height to z (a re-anchoring on a floor-seeing source, or a
  // change of floor level); the baro's offset moves with it, so the pressure
  // height stays consistent.
  void reset_height(double z, double sigma);

  TimeNs time() const noexcept { return t_; }
  const Vector& state() const noexcept { return x_; }
  const Matrix& covariance() const noexcept { return P_; }
  Eigen::Vector3d position() const { return x_.segment<3>(kP); }
  Eigen::Vector3d velocity() const { return x_.segment<3>(kV); }
  double yaw() const noexcept { return x_(kYaw); }

  // The mean-only part of predict(): advances (p, v, yaw) of `x` by dt with
  // the given inputs. Used to predict the published estimate past the filter.
  static void propagate_mean(Vector& x, double dt, const ImuInput* imu, double roll, double pitch);

 private:
  template <int M>
  UpdateResult update(const Eigen::Matrix<double, M, 1>& innovation, const Eigen::Matrix<double, M, kN>& H,
                      const Eigen::Matrix<double, M, M>& R, double gate, bool apply);

  FilterNoise noise_;
  bool initialised_ = false;
  bool heading_reference_ = true;
  TimeNs t_ = 0;
  Vector x_ = Vector::Zero();
  Matrix P_ = Matrix::Zero();
};

}  // namespace estimation::fusion
