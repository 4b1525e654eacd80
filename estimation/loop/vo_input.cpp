#include "estimation/loop/vo_input.hpp"

#include <cmath>

namespace estimation::loop {

fusion::OdometryInput GroundCameraInput::convert(const vo::OdometerOutput& o) {
  fusion::OdometryInput in;
  in.t = o.t;
  in.detail = static_cast<std::uint8_t>(o.reason);
  in.chain_start = true;  // the odometer's next increment starts from this frame
  if (o.valid && have_prev_) {
    // The increment is measured in the odometer's world frame; its heading
    // before the increment is the present one minus the increment.
    const double yaw_prev = o.yaw - o.dyaw;
    const double c = std::cos(yaw_prev), s = std::sin(yaw_prev);
    Eigen::Matrix3d J;
    J << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
    in.valid = true;
    in.t_prev = prev_t_;
    in.dx = c * o.dx + s * o.dy;
    in.dy = -s * o.dx + c * o.dy;
    in.dyaw = o.dyaw;
    in.covariance = J * o.increment_covariance * J.transpose();
  } else {
    in.valid = false;
    in.restart = o.valid || o.reason == vo::NoMeasurementReason::first_frame;
  }
  prev_t_ = o.t;
  have_prev_ = true;
  return in;
}

}  // namespace estimation::loop
