#pragma once
// The ground-camera odometer's outputs as the fusion takes them: increments
// in the level body frame of the previous frame (the odometer gives them in
// its own world frame, whose yaw drifts; the fusion must not care).
#include "estimation/fusion/fusion_types.hpp"
#include "estimation/vo/ground_plane_odometer.hpp"

namespace estimation::loop {

class GroundCameraInput {
 public:
  fusion::OdometryInput convert(const vo::OdometerOutput& out);
  void reset() noexcept { have_prev_ = false; }

 private:
  bool have_prev_ = false;
  fusion::TimeNs prev_t_ = 0;
};

}  // namespace estimation::loop
