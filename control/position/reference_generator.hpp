#pragma once
// Reference generation for the position controller: position, velocity and
// acceleration that are always continuous in position and velocity, bounded
// in velocity and acceleration, so the controller never sees a step.
//
// Modes:
//  - go_to(goal): a straight segment from rest to rest, speed limited, with a
//    smooth (sin^2) acceleration pulse to speed up and to slow down, so the
//    feed-forward acceleration has no steps either. If the reference is
//    moving, it brakes first.
//  - brake(): decelerate at the acceleration limit, then hold.
//  - set_velocity(v): ramp to a velocity at the acceleration limit and keep it
//    (landing descends like this).
// shift(delta) moves the reference by an estimator's reset delta, so a jump of
// the estimate leaves the error (estimate - reference) unchanged; the goal
// stays where it is in the world frame: a segment in progress finishes shifted,
// then a short smooth segment corrects by the delta.
// step() neither allocates nor blocks.
#include <Eigen/Core>

#include "hal/kit/angles.hpp"

namespace control {

struct ReferenceLimits {
  double speed_xy = 1.0;      // [m/s]
  double climb_rate = 0.8;    // [m/s]
  double descent_rate = 0.6;  // [m/s]
  double accel_xy = 1.2;      // peak [m/s^2]
  double accel_z = 1.0;       // peak [m/s^2]
  double yaw_rate = 0.8;      // [rad/s]
};

struct Reference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw = 0;
  double yaw_rate = 0;
};

class ReferenceGenerator {
 public:
  enum class Mode { hold, segment, velocity };

  explicit ReferenceGenerator(const ReferenceLimits& limits = {}) : limits_(limits) {}

  const ReferenceLimits& limits() const { return limits_; }
  void set_limits(const ReferenceLimits& l) { limits_ = l; }

  // Holds at p (at rest), e.g. on the floor before take-off.
  void reset_to(const Eigen::Vector3d& p, double yaw);
  void go_to(const Eigen::Vector3d& goal, double yaw);
  void brake();
  void set_velocity(const Eigen::Vector3d& v);
  void set_yaw_goal(double yaw) { yaw_goal_ = hal::kit::wrap_angle(yaw); }
  void shift(const Eigen::Vector3d& delta);

  // Advances by dt seconds and returns the reference at the new time.
  const Reference& step(double dt);

  const Reference& current() const { return ref_; }
  Mode mode() const { return mode_; }
  // At the goal (or braked to a stop), at rest, yaw reached.
  bool settled() const;

 private:
  void start_segment();
  void step_velocity(double dt);
  void step_yaw(double dt);

  ReferenceLimits limits_;
  Reference ref_;
  Mode mode_ = Mode::hold;
  // Segment (s along unit direction u from start_).
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dir_ = Eigen::Vector3d::Zero();
  double length_ = 0, v_peak_ = 0, a_line_ = 0, t_acc_ = 0, t_cruise_ = 0, t_seg_ = 0;
  bool goal_pending_ = false;  // go_to() while moving: brake, then start
  Eigen::Vector3d correction_ = Eigen::Vector3d::Zero();  // resets during a segment, applied at its end
  // Velocity mode.
  Eigen::Vector3d v_target_ = Eigen::Vector3d::Zero();
  double yaw_goal_ = 0;
};

}  // namespace control
