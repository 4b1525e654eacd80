#include "estimation/vo/ground_plane_odometer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <utility>
#include <vector>

#include "hal/kit/camera_model.hpp"
#include "estimation/vo/floor_geometry.hpp"
#include "estimation/vo/grid_feature_tracker.hpp"
#include "estimation/vo/gyro_yaw.hpp"
#include "estimation/vo/image_health.hpp"
#include "estimation/vo/motion_filter.hpp"
#include "estimation/vo/msac.hpp"
#include "estimation/vo/planar_motion.hpp"
#include "estimation/vo/tilt_estimator.hpp"
#include "hal/kit/angles.hpp"

namespace estimation::vo {

namespace {

using SteadyClock = std::chrono::steady_clock;

std::int64_t ns_since(SteadyClock::time_point t0) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now() - t0).count();
}

using hal::kit::wrap_angle;

ConstantAccelerationFilter::Noise filter_noise(const FilterConfig& f) {
  return {f.accel_noise_xy, f.accel_noise_yaw};
}

TiltEstimator::Settings tilt_settings(const AttitudeAidConfig& a, const MsacConfig& m) {
  TiltEstimator::Settings s;
  s.max_scale_change = m.max_scale_change;
  s.max_correction = a.tilt_correction_max_rad;
  s.walk_sigma = a.tilt_process_sigma_rad_per_s;
  s.step_variance_inflation = a.tilt_step_variance_inflation;
  s.per_frame = a.tilt_per_frame;
  s.relative_step_variance_inflation = a.tilt_change_variance_inflation;
  return s;
}

GyroYawCalibrator::Settings gyro_settings(const AttitudeAidConfig& a) {
  GyroYawCalibrator::Settings s;
  s.scale_initial = a.gyro_scale_initial;
  s.estimate = a.estimate_gyro_scale;
  return s;
}

}  // namespace

struct GroundPlaneOdometer::State {
  State(const CameraModel& camera, const Eigen::Isometry3d& T, const OdometerConfig& c)
      : cam(camera),
        T_BS(T),
        cfg(c),
        tracker(c.features, c.tracker, camera.width, camera.height),
        filter(filter_noise(c.filter)),
        tilt(tilt_settings(c.aid, c.msac)),
        gyro_cal(gyro_settings(c.aid)),
        rng(c.msac.seed) {
    if (c.tracker.half_resolution && camera.width >= c.tracker.half_resolution_min_width) texture_block = 4;
    const std::size_t cap = static_cast<std::size_t>(std::max(c.features.max_features, 16)) * 2 + 64;
    for (auto* v : {&xn_prev, &xn_cur, &f_prev, &f_cur, &in_f_prev, &in_f_cur, &in_xn_prev, &in_xn_cur})
      v->reserve(cap);
    predicted.reserve(cap);
    index.reserve(cap);
    mask.reserve(cap);
    keep.reserve(cap);
  }

  CameraModel cam;
  Eigen::Isometry3d T_BS;
  OdometerConfig cfg;
  GridFeatureTracker tracker;
  ConstantAccelerationFilter filter;
  TiltEstimator tilt;
  GyroYawCalibrator gyro_cal;
  SeededRng rng;
  // Texture is measured on blocks of 2x2 pixels of the image the tracker works on.
  int texture_block = 2;

  // The anchor: the frame the tracker's points belong to.
  bool have_prev = false;
  TimeNs prev_t = 0;
  double prev_roll = 0.0, prev_pitch = 0.0, prev_height = 0.0;
  std::optional<double> prev_yaw;
  // Gyro rotation accumulated since the anchor, and the last rate sample.
  Eigen::Matrix3d gyro_acc = Eigen::Matrix3d::Identity();
  bool gyro_acc_valid = true;
  std::optional<Eigen::Vector3d> last_rate;
  bool have_last_input = false;
  TimeNs last_input_t = 0;
  TimeNs last_measurement_t = 0;
  bool have_measurement = false;

  Pose2 pose{};
  Eigen::Matrix3d pose_cov = Eigen::Matrix3d::Zero();
  // The last measured motion in its level frame, for predicting the next.
  bool have_motion = false;
  PlanarMotion last_motion{};
  double last_motion_dt = 0.0;

  // Per-frame scratch, reserved once.
  std::vector<Eigen::Vector2d> xn_prev, xn_cur, f_prev, f_cur, in_f_prev, in_f_cur, in_xn_prev,
      in_xn_cur;
  std::vector<int> index;
  std::vector<std::uint8_t> mask, keep;
  std::vector<cv::Point2f> predicted;

  // Where each tracked point should appear in the new frame if the body kept
  // its last velocity, seen with the new frame's attitude and height. False
  // (no prediction) when there is no recent motion or a point leaves the floor.
  bool predict(const FloorProjector& pp, const FloorProjector& pc, double dt) {
    predicted.clear();
    if (!cfg.tracker.predict_motion || !have_motion || !(last_motion_dt > 0.0)) return false;
    const double k = dt / last_motion_dt;
    if (!(k > 0.0) || k > 3.0) return false;
    // Motion prev -> cur in L_prev: p_prev = R(yaw) p_cur + t, so p_cur = R(-yaw) (p_prev - t).
    const double yaw = last_motion.dyaw * k;
    const double c = std::cos(yaw), sn = std::sin(yaw);
    const Eigen::Vector2d t(last_motion.tx * k, last_motion.ty * k);
    for (const cv::Point2f& p : tracker.points()) {
      Eigen::Vector2d xn, fp, xc;
      if (!pixel_to_normalized(cam, {p.x, p.y}, xn) || !pp.back_project(xn, fp)) return false;
      const Eigen::Vector2d d = fp - t;
      const Eigen::Vector2d fc(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y());
      if (!pc.project(fc, xc)) return false;
      const Eigen::Vector2d px = normalized_to_pixel(cam, xc);
      if (!px.allFinite()) return false;
      predicted.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
    }
    return true;
  }

  void fill_pose(OdometerOutput& out, const FrameInput& f) const {
    out.x = pose.x;
    out.y = pose.y;
    out.z = f.height;
    out.yaw = f.yaw ? wrap_angle(*f.yaw) : pose.yaw;
    const Eigen::Vector3d v = filter.initialised() ? filter.velocity() : Eigen::Vector3d::Zero();
    out.vx = v.x();
    out.vy = v.y();
    out.vyaw = v.z();
    out.covariance = pose_cov;
  }

  void set_anchor(const FrameInput& f) {
    have_prev = true;
    prev_t = f.t;
    prev_roll = f.roll;
    prev_pitch = f.pitch;
    prev_height = f.height;
    prev_yaw = f.yaw;
    gyro_acc.setIdentity();
    gyro_acc_valid = true;
  }

  // The chain of measured increments breaks at frame f: coast over the lost
  // interval with the filtered velocity (only shortly after a measurement),
  // then make f the new anchor.
  void restart_chain(const FrameInput& f, std::span<const std::uint8_t> keep_mask) {
    if (have_prev && filter.initialised() && have_measurement) {
      const double dt = hal::to_seconds(f.t - prev_t);
      const double since = hal::to_seconds(f.t - last_measurement_t);
      if (dt > 0.0 && since <= cfg.health.max_frame_gap_s) {
        const Eigen::Vector3d v = filter.velocity();
        pose.x += v.x() * dt;
        pose.y += v.y() * dt;
        if (!f.yaw) pose.yaw = wrap_angle(pose.yaw + v.z() * dt);
        filter.predict(dt);
        const Eigen::Vector3d vv = filter.velocity_variance();
        pose_cov.diagonal() += vv * dt * dt;
      }
    }
    if (f.yaw) pose.yaw = wrap_angle(*f.yaw);
    tracker.end_frame(keep_mask);
    set_anchor(f);
    have_motion = false;
  }

  void accumulate_gyro(const FrameInput& f, double dt_in) {
    if (f.gyro_delta) {
      gyro_acc = gyro_acc * f.gyro_delta->normalized().toRotationMatrix();
    } else if (f.gyro_rate && last_rate && dt_in > 0.0) {
      gyro_acc = gyro_acc * rotation_from_rates(*last_rate, *f.gyro_rate, dt_in);
    } else {
      gyro_acc_valid = false;
    }
  }
};

GroundPlaneOdometer::GroundPlaneOdometer(const CameraModel& camera, const Eigen::Isometry3d& T_BS,
                                         const OdometerConfig& config)
    : s_(std::make_unique<State>(camera, T_BS, config)) {}

GroundPlaneOdometer::~GroundPlaneOdometer() = default;
GroundPlaneOdometer::GroundPlaneOdometer(GroundPlaneOdometer&&) noexcept = default;
GroundPlaneOdometer& GroundPlaneOdometer::operator=(GroundPlaneOdometer&&) noexcept = default;

const OdometerConfig& GroundPlaneOdometer::config() const { return s_->cfg; }
const CameraModel& GroundPlaneOdometer::camera() const { return s_->cam; }

void GroundPlaneOdometer::reset(const Pose2& initial) {
  State& s = *s_;
  s.tracker.reset();
  s.filter.reset();
  s.tilt.reset();
  s.gyro_cal.reset();
  s.rng.reseed(s.cfg.msac.seed);
  s.have_prev = false;
  s.have_last_input = false;
  s.have_measurement = false;
  s.have_motion = false;
  s.last_rate.reset();
  s.gyro_acc.setIdentity();
  s.gyro_acc_valid = true;
  s.pose = initial;
  s.pose.yaw = wrap_angle(initial.yaw);
  s.pose_cov.setZero();
}

OdometerOutput GroundPlaneOdometer::process(const FrameInput& f) {
  State& s = *s_;
  const OdometerConfig& cfg = s.cfg;
  const auto t_start = SteadyClock::now();
  OdometerOutput out;
  out.t = f.t;
  auto finish = [&](NoMeasurementReason reason) -> OdometerOutput {
    out.valid = reason == NoMeasurementReason::none;
    out.reason = reason;
    s.fill_pose(out, f);
    out.quality.cell_coverage = s.tracker.coverage();
    if (s.cfg.aid.estimate_tilt_correction) {
      out.quality.tilt_correction_roll = s.tilt.correction().x();
      out.quality.tilt_correction_pitch = s.tilt.correction().y();
      out.quality.tilt_sigma_roll = std::sqrt(s.tilt.covariance()(0, 0));
      out.quality.tilt_sigma_pitch = std::sqrt(s.tilt.covariance()(1, 1));
    }
    if (s.cfg.aid.use_gyro_yaw) out.quality.gyro_scale = s.gyro_cal.scale();
    out.timings_ns.total = ns_since(t_start);
    return out;
  };

  // --- input checks -------------------------------------------------------
  const bool good_input = !f.image.empty() && f.image.type() == CV_8UC1 &&
                          f.image.cols == s.cam.width && f.image.rows == s.cam.height &&
                          std::isfinite(f.roll) && std::isfinite(f.pitch) &&
                          std::isfinite(f.height) && f.height > 0.0 &&
                          (!f.yaw || std::isfinite(*f.yaw)) &&
                          (!s.have_last_input || f.t > s.last_input_t) && is_valid(s.cam);
  if (!good_input) return finish(NoMeasurementReason::bad_input);
  const double dt_in = s.have_last_input ? hal::to_seconds(f.t - s.last_input_t) : 0.0;
  if (s.have_prev) s.accumulate_gyro(f, dt_in);
  s.have_last_input = true;
  s.last_input_t = f.t;
  s.last_rate = f.gyro_rate;

  const ImageStats stats = image_stats(f.image, s.texture_block);
  out.quality.mean_intensity = stats.mean_intensity;
  out.quality.texture = stats.texture;
  out.quality.noise = stats.noise;
  out.quality.texture_snr = stats.texture_snr;
  // A dark or flat frame is skipped: the tracker keeps its anchor and the next
  // good frame is tracked against it.
  if (stats.mean_intensity < cfg.health.min_mean_intensity)
    return finish(NoMeasurementReason::image_too_dark);
  if (stats.texture < cfg.health.min_texture || stats.texture_snr < cfg.health.min_texture_snr)
    return finish(NoMeasurementReason::textureless);

  if (s.have_prev && hal::to_seconds(f.t - s.prev_t) > cfg.health.max_frame_gap_s) {
    s.tracker.reset();
    s.have_prev = false;
    s.filter.reset();
    s.have_measurement = false;
    s.have_motion = false;
    const auto t_track = SteadyClock::now();
    s.tracker.track(f.image);
    out.timings_ns.track = ns_since(t_track);
    const auto t_det = SteadyClock::now();
    out.quality.detected = s.tracker.end_frame({});
    out.timings_ns.detect = ns_since(t_det);
    if (f.yaw) s.pose.yaw = wrap_angle(*f.yaw);
    s.set_anchor(f);
    return finish(NoMeasurementReason::frame_gap);
  }

  // --- tracking -----------------------------------------------------------
  const bool yaw_fed = f.yaw.has_value() && s.prev_yaw.has_value();
  const bool tilt_on = cfg.aid.estimate_tilt_correction && !yaw_fed;
  const Eigen::Vector2d dtilt = tilt_on ? s.tilt.correction() : Eigen::Vector2d::Zero();
  const FloorProjector proj_prev(s.T_BS, s.prev_roll + dtilt.x(), s.prev_pitch + dtilt.y(),
                                 s.prev_height);
  const FloorProjector proj_cur(s.T_BS, f.roll + dtilt.x(), f.pitch + dtilt.y(), f.height);
  const auto t_track = SteadyClock::now();
  const bool predicted =
      s.have_prev && s.predict(proj_prev, proj_cur, hal::to_seconds(f.t - s.prev_t));
  const int tracked =
      predicted ? s.tracker.track(f.image, s.predicted, cfg.tracker.levels_with_prediction)
                : s.tracker.track(f.image);
  out.timings_ns.track = ns_since(t_track);
  out.quality.tracked = tracked;
  auto end_and_restart = [&](NoMeasurementReason reason,
                             std::span<const std::uint8_t> keep_mask) -> OdometerOutput {
    const auto t_det = SteadyClock::now();
    s.restart_chain(f, keep_mask);
    out.timings_ns.detect = ns_since(t_det);
    return finish(reason);
  };
  if (!s.have_prev) {
    const auto t_det = SteadyClock::now();
    out.quality.detected = s.tracker.end_frame({});
    out.timings_ns.detect = ns_since(t_det);
    if (f.yaw) s.pose.yaw = wrap_angle(*f.yaw);
    s.set_anchor(f);
    return finish(NoMeasurementReason::first_frame);
  }
  if (tracked < cfg.health.min_tracked) return end_and_restart(NoMeasurementReason::too_few_tracks, {});

  // --- undistortion and back-projection onto the floor ---------------------
  const auto t_undist = SteadyClock::now();
  const auto prev_px = s.tracker.prev_matched();
  const auto cur_px = s.tracker.cur_matched();
  s.xn_prev.clear();
  s.xn_cur.clear();
  s.f_prev.clear();
  s.f_cur.clear();
  s.index.clear();
  for (std::size_t i = 0; i < cur_px.size(); ++i) {
    Eigen::Vector2d xp, xc, fp, fc;
    if (!pixel_to_normalized(s.cam, {prev_px[i].x, prev_px[i].y}, xp) ||
        !pixel_to_normalized(s.cam, {cur_px[i].x, cur_px[i].y}, xc))
      continue;
    if (!proj_prev.back_project(xp, fp) || !proj_cur.back_project(xc, fc)) continue;
    s.xn_prev.push_back(xp);
    s.xn_cur.push_back(xc);
    s.f_prev.push_back(fp);
    s.f_cur.push_back(fc);
    s.index.push_back(static_cast<int>(i));
  }
  out.timings_ns.undistort = ns_since(t_undist);
  const std::size_t m = s.f_cur.size();
  double range = proj_cur.axis_range();
  if (!(range > 0.0)) range = f.height;
  const double focal = mean_focal(s.cam);
  if (static_cast<int>(m) < cfg.health.min_tracked)
    return end_and_restart(NoMeasurementReason::degenerate_geometry, {});

  // --- outlier rejection --------------------------------------------------
  const auto t_out = SteadyClock::now();
  s.mask.assign(m, 0);
  MsacSettings ms;
  ms.max_iterations = std::max(1, cfg.msac.iterations);
  ms.confidence = cfg.msac.confidence;
  MsacResult mr;
  if (cfg.outlier_model == OutlierModel::homography) {
    ms.threshold = cfg.msac.homography_threshold_px / focal;
    mr = msac_homography(s.xn_prev, s.xn_cur, ms, s.rng, s.mask);
  } else {
    ms.threshold = cfg.msac.ground_threshold_m > 0.0 ? cfg.msac.ground_threshold_m
                                                     : cfg.msac.ground_threshold_px * range / focal;
    ms.max_scale_change = cfg.msac.max_scale_change;
    mr = msac_ground_motion(s.f_prev, s.f_cur, ms, s.rng, s.mask);
  }
  out.timings_ns.outliers = ns_since(t_out);
  // Tracker keep-mask: inliers survive; outliers are dropped and replaced.
  s.keep.assign(cur_px.size(), 0);
  for (std::size_t j = 0; j < m; ++j)
    if (s.mask[j]) s.keep[static_cast<std::size_t>(s.index[j])] = 1;
  out.quality.inliers = mr.found ? mr.inliers : 0;
  out.quality.inlier_ratio = tracked > 0 ? static_cast<double>(out.quality.inliers) / tracked : 0.0;
  if (!mr.found || out.quality.inliers < cfg.health.min_inliers)
    return end_and_restart(NoMeasurementReason::too_few_inliers, {});
  if (out.quality.inlier_ratio < cfg.health.min_inlier_ratio)
    return end_and_restart(NoMeasurementReason::low_inlier_ratio, {});

  // --- motion solve -------------------------------------------------------
  const auto t_solve = SteadyClock::now();
  s.in_f_prev.clear();
  s.in_f_cur.clear();
  s.in_xn_prev.clear();
  s.in_xn_cur.clear();
  for (std::size_t j = 0; j < m; ++j) {
    if (!s.mask[j]) continue;
    s.in_f_prev.push_back(s.f_prev[j]);
    s.in_f_cur.push_back(s.f_cur[j]);
    s.in_xn_prev.push_back(s.xn_prev[j]);
    s.in_xn_cur.push_back(s.xn_cur[j]);
  }
  const double dt = hal::to_seconds(f.t - s.prev_t);
  // The roll/pitch correction (onboard mode). In per-frame mode the new frame
  // gets its own, and its inliers are back-projected again with it.
  FloorProjector proj_solve = proj_cur;
  if (tilt_on) {
    const TiltFrame tp{s.prev_roll, s.prev_pitch, s.prev_height};
    const TiltFrame tc{f.roll, f.pitch, f.height};
    // The least match noise the tilt step assumes, from this frame's texture
    // over its noise (a tracker's position noise goes as their inverse).
    s.tilt.set_min_match_sigma(cfg.aid.tilt_match_noise_px_snr /
                               (std::max(out.quality.texture_snr, 1.0) * focal));
    s.tilt.observe(s.T_BS, tp, tc, s.in_xn_prev, s.in_xn_cur, dt);
    if (cfg.aid.tilt_per_frame) {
      const Eigen::Vector2d c = s.tilt.correction(), a = s.tilt.pair_anchor_correction();
      proj_solve = FloorProjector(s.T_BS, f.roll + c.x(), f.pitch + c.y(), f.height);
      const FloorProjector proj_anchor(s.T_BS, s.prev_roll + a.x(), s.prev_pitch + a.y(), s.prev_height);
      for (std::size_t j = 0; j < s.in_xn_cur.size(); ++j)
        if (!proj_solve.back_project(s.in_xn_cur[j], s.in_f_cur[j]) ||
            !proj_anchor.back_project(s.in_xn_prev[j], s.in_f_prev[j]))
          return end_and_restart(NoMeasurementReason::degenerate_geometry, {});
    }
  }
  // Take out the relative scale (height noise) about the new camera's nadir.
  if (cfg.msac.max_scale_change > 0.0) {
    const Eigen::Vector2d nadir = proj_solve.camera_in_L().head<2>();
    const double sc = fit_scale_about(s.in_f_prev, s.in_f_cur, nadir, cfg.msac.max_scale_change);
    for (auto& p : s.in_f_cur) p = nadir + sc * (p - nadir);
    out.quality.scale_change = sc - 1.0;
  }
  PlanarMotion mot;
  const bool solved =
      cfg.solver == MotionSolver::linear_lm
          ? solve_linear_lm(s.in_f_prev, s.in_f_cur, cfg.lm.max_iterations, cfg.lm.tolerance, mot)
          : solve_rigid_closed_form(s.in_f_prev, s.in_f_cur, mot);
  if (!solved) return end_and_restart(NoMeasurementReason::degenerate_geometry, s.keep);
  const double n_in = static_cast<double>(s.in_f_cur.size());
  const double rms = rms_residual(mot, s.in_f_prev, s.in_f_cur);
  out.quality.residual_m = rms;
  out.quality.residual_px = rms * focal / range;
  if (out.quality.residual_px > cfg.health.max_residual_px)
    return end_and_restart(NoMeasurementReason::high_residual, {});

  // Increment variances from the fit: per-coordinate residual variance over
  // the number of points (translation) and over the spread (rotation).
  Eigen::Vector2d mean_cur = Eigen::Vector2d::Zero(), mean_prev = Eigen::Vector2d::Zero();
  for (std::size_t j = 0; j < s.in_f_cur.size(); ++j) {
    mean_cur += s.in_f_cur[j];
    mean_prev += s.in_f_prev[j];
  }
  mean_cur /= n_in;
  mean_prev /= n_in;
  double spread = 0.0;
  for (const auto& p : s.in_f_cur) spread += (p - mean_cur).squaredNorm();
  const double sigma2 = rms * rms * n_in / std::max(1.0, 2.0 * n_in - 3.0);
  const double var_t = std::max(sigma2 / n_in, cfg.filter.meas_sigma_xy_m * cfg.filter.meas_sigma_xy_m);
  double var_yaw = std::max(sigma2 / std::max(spread, 1e-9),
                            cfg.filter.meas_sigma_yaw_rad * cfg.filter.meas_sigma_yaw_rad);

  // --- gyro heading (onboard mode) ----------------------------------------
  if (!yaw_fed && cfg.aid.use_gyro_yaw && s.gyro_acc_valid) {
    const double g = gyro_heading_increment(s.prev_roll, s.prev_pitch, s.gyro_acc);
    const double gyro_var = cfg.aid.gyro_yaw_sigma_rad_per_s * cfg.aid.gyro_yaw_sigma_rad_per_s * dt;
    const double gc = s.gyro_cal.corrected(g, dt);
    const double var_g = s.gyro_cal.scale() * s.gyro_cal.scale() * gyro_var +
                         s.gyro_cal.calibration_variance(g, dt);
    out.quality.yaw_innovation = mot.dyaw - gc;
    s.gyro_cal.observe(g, mot.dyaw, var_yaw, gyro_var, dt);
    if (var_g > 0.0 && std::abs(mot.dyaw - gc) < 5.0 * std::sqrt(var_yaw + var_g)) {
      const double w = var_g / (var_g + var_yaw);  // weight of the visual increment
      mot.dyaw = w * mot.dyaw + (1.0 - w) * gc;
      var_yaw = var_yaw * var_g / (var_yaw + var_g);
      // Translation consistent with the fused rotation, through the centroids.
      const double c = std::cos(mot.dyaw), sn = std::sin(mot.dyaw);
      mot.tx = mean_prev.x() - (c * mean_cur.x() - sn * mean_cur.y());
      mot.ty = mean_prev.y() - (sn * mean_cur.x() + c * mean_cur.y());
    }
  }
  out.timings_ns.solve = ns_since(t_solve);

  // --- world increment, health, filter, integration ------------------------
  const auto t_filter = SteadyClock::now();
  const double heading = s.prev_yaw ? *s.prev_yaw : s.pose.yaw;
  const double ch = std::cos(heading), sh = std::sin(heading);
  const Eigen::Vector3d inc(ch * mot.tx - sh * mot.ty, sh * mot.tx + ch * mot.ty, mot.dyaw);
  out.dx = inc.x();
  out.dy = inc.y();
  out.dyaw = inc.z();
  out.increment_covariance = Eigen::Vector3d(var_t, var_t, var_yaw).asDiagonal();
  if (!(dt > 0.0) || inc.head<2>().norm() > cfg.health.max_speed_m_s * dt ||
      std::abs(inc.z()) > cfg.health.max_yaw_rate_rad_s * dt)
    return end_and_restart(NoMeasurementReason::motion_jump, {});

  const Eigen::Vector3d var_inc(var_t, var_t, var_yaw);
  if (cfg.filter.enabled) s.filter.update(dt, inc, var_inc);
  Eigen::Vector3d step = inc;
  if (cfg.filter.enabled && cfg.filter.integrate_filtered) step = s.filter.velocity() * dt;
  // Pose covariance: the heading's uncertainty swings the translation.
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -step.y();
  F(1, 2) = step.x();
  s.pose_cov = F * s.pose_cov * F.transpose();
  s.pose_cov.diagonal() += var_inc;
  s.pose.x += step.x();
  s.pose.y += step.y();
  s.pose.yaw = f.yaw ? wrap_angle(*f.yaw) : wrap_angle(s.pose.yaw + step.z());
  if (f.yaw) s.pose_cov(2, 2) = 0.0;
  s.have_measurement = true;
  s.last_measurement_t = f.t;
  s.have_motion = true;
  s.last_motion = mot;
  s.last_motion_dt = dt;
  out.timings_ns.filter = ns_since(t_filter);

  const auto t_det = SteadyClock::now();
  out.quality.detected = s.tracker.end_frame(s.keep);
  out.timings_ns.detect = ns_since(t_det);
  s.set_anchor(f);
  return finish(NoMeasurementReason::none);
}

}  // namespace estimation::vo
