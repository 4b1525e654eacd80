#include "estimation/vo/ground_plane_odometer.hpp"

namespace estimation::vo {

OdometerConfig OdometerConfig::shared_tilt() {
  OdometerConfig c;
  c.aid.tilt_per_frame = false;
  c.aid.tilt_step_variance_inflation = 50.0;
  c.filter.meas_sigma_yaw_rad = 0.004;
  return c;
}

OdometerConfig OdometerConfig::paper_plain() {
  OdometerConfig c;
  c.outlier_model = OutlierModel::homography;
  c.solver = MotionSolver::linear_lm;
  c.features.redetect = RedetectPolicy::every_frame;
  c.features.max_features = 150;
  c.features.min_distance_px = 10.0;
  c.features.block_size = 3;
  c.tracker.half_resolution = false;
  c.tracker.predict_motion = false;
  c.tracker.compensate_exposure = false;
  c.tracker.window_px = 21;
  c.tracker.levels = 3;
  c.tracker.max_iterations = 30;
  c.tracker.epsilon_px = 0.01;
  c.tracker.forward_backward = false;
  c.msac.iterations = 500;
  c.msac.max_scale_change = 0.0;
  c.msac.confidence = 0.995;
  c.filter.integrate_filtered = true;
  c.filter.meas_sigma_yaw_rad = 0.004;
  c.aid.estimate_tilt_correction = false;
  c.aid.use_gyro_yaw = false;
  return c;
}

const char* to_string(NoMeasurementReason r) {
  switch (r) {
    case NoMeasurementReason::none: return "none";
    case NoMeasurementReason::first_frame: return "first_frame";
    case NoMeasurementReason::bad_input: return "bad_input";
    case NoMeasurementReason::image_too_dark: return "image_too_dark";
    case NoMeasurementReason::textureless: return "textureless";
    case NoMeasurementReason::too_few_tracks: return "too_few_tracks";
    case NoMeasurementReason::too_few_inliers: return "too_few_inliers";
    case NoMeasurementReason::low_inlier_ratio: return "low_inlier_ratio";
    case NoMeasurementReason::high_residual: return "high_residual";
    case NoMeasurementReason::degenerate_geometry: return "degenerate_geometry";
    case NoMeasurementReason::motion_jump: return "motion_jump";
    case NoMeasurementReason::frame_gap: return "frame_gap";
  }
  return "unknown";
}

}  // namespace estimation::vo
