#pragma once
// Ground-camera visual odometer (reference paper, section 4): features tracked
// between consecutive frames of a downward camera, outliers rejected by MSAC,
// matches back-projected onto the floor (z = 0 in W) from height and attitude,
// the planar motion (dx, dy, dyaw) solved, a constant-acceleration Kalman
// filter (equation 12) as last stage, and the increments integrated into a
// pose. Platform-free: no threads, no HAL, no I/O.
//
// Frames (DESIGN.md): W z up, floor at z = 0; B x forward, y left, z up; the
// camera S uses the OpenCV frame. R_WB = Rz(yaw) Ry(pitch) Rx(roll). T_BS is
// the camera's pose in the body frame (EuRoC sensor.yaml).
//
// This header is the stable public interface; it may grow, it does not break.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "hal/kit/camera_model.hpp"
#include "hal/time.hpp"

namespace estimation::vo {

using TimeNs = hal::TimeNs;

// The project's camera model (pinhole + radial-tangential, hal/kit).
using CameraModel = hal::kit::CameraModel;

enum class OutlierModel {
  homography,         // paper: MSAC on the inter-frame homography (4-point)
  ground_motion_2pt,  // MSAC on the floor motion (dx, dy, dyaw) itself (2-point)
};

enum class MotionSolver {
  linear_lm,          // paper: linear LS in (dx, dy, cos, sin), then LM on (dx, dy, dyaw)
  closed_form_rigid,  // exact 2D rigid fit (Kabsch/Umeyama in the plane)
};

enum class RedetectPolicy {
  every_frame,        // paper, plainly: detect a full new set on every frame
  empty_cells,        // keep tracks; detect only in grid cells that lack features
};

struct FeatureConfig {
  int max_features = 100;       // total over the image
  int grid_cols = 8;            // features are kept spread over a grid of cells
  int grid_rows = 5;
  double quality_level = 0.01;  // goodFeaturesToTrack, relative to the cell's best corner
  double min_distance_px = 10.0;
  int block_size = 5;
  RedetectPolicy redetect = RedetectPolicy::empty_cells;
  // With empty_cells: detect only when fewer than this fraction of cells hold a track.
  double redetect_cell_fraction = 0.85;
  int border_px = 8;            // no features this close to the image border
};

struct TrackerConfig {
  // Track on the image halved by 2x2 averaging (752x480 -> 376x240): a quarter
  // of the pixels to filter, and each window covers twice the floor. Pixel
  // coordinates in and out of the odometer stay those of the full image.
  // Applies only to images at least half_resolution_min_width wide.
  bool half_resolution = true;
  int half_resolution_min_width = 640;
  int window_px = 11;           // pyramidal LK window (square, odd), in tracked-image pixels
  int levels = 2;               // pyramid levels above the full image (paper: 3)
  int max_iterations = 10;
  double epsilon_px = 0.03;
  bool forward_backward = false;   // track back and drop matches that do not return
  double max_forward_backward_px = 0.5;
  double max_klt_error = 30.0;      // mean absolute intensity residual per pixel
  // LK's minimum-eigenvalue test (OpenCV units): drops points on flat image patches.
  double min_eigen_threshold = 1e-4;
  // Start LK from where the last motion (constant velocity) and the new
  // attitude and height put each point; then fewer levels are needed (when
  // fewer than half the points track, LK searches again over all levels).
  bool predict_motion = true;
  int levels_with_prediction = 0;
  // Scale each frame's brightness to the previous frame's mean when it changed
  // by more than the threshold (auto exposure): LK assumes constant brightness.
  bool compensate_exposure = true;
  double exposure_threshold = 0.02;
};

struct MsacConfig {
  int iterations = 60;             // upper bound; adaptive stop on confidence
  double confidence = 0.995;
  double homography_threshold_px = 1.5;   // reprojection distance, undistorted pixels
  double ground_threshold_m = 0.0;        // 0: derived from ground_threshold_px at the height
  double ground_threshold_px = 1.5;       // floor threshold as an image distance
  std::uint64_t seed = 0x5eed0d0e7e11ULL;  // deterministic sampling
  // Noise in the fed height scales one frame's floor points against the
  // other's (at the edge of a wide lens, 0.3 % of 1.6 m is over a pixel). Up to
  // this relative change, the 2-point samples and the solve first take out a
  // scale about the new frame's camera nadir (0: strictly rigid, as the paper).
  double max_scale_change = 0.03;
};

struct LmConfig {
  int max_iterations = 5;   // paper: 2-5 are enough
  double tolerance = 1e-12;
};

// Constant-acceleration Kalman filter of equation 12 on (vx, vy, vyaw, ax, ay, ayaw),
// measured by the increments (dx, dy, dyaw) = dt * velocity.
struct FilterConfig {
  bool enabled = true;
  double accel_noise_xy = 4.0;      // process noise: jerk spectral density, (m/s^3)^2 s
  double accel_noise_yaw = 8.0;     // (rad/s^3)^2 s
  double meas_sigma_xy_m = 0.003;   // floor of the increment's standard deviation
  // The yaw floor is small: the fit's own variance is honest (on DS1-DS4 the
  // visual yaw increment errs by 0.003-0.004 degrees rms per frame, and the
  // fit claims 0.006), and a larger floor hands the heading to the gyro.
  // paper_plain() keeps the 0.004 rad used before the per-frame tilt.
  double meas_sigma_yaw_rad = 0.0002;
  // Integrate the filtered increments (paper) or the measured ones into the pose.
  bool integrate_filtered = false;
};

// Aids for the onboard attitude mode (yaw not fed, roll/pitch biased).
struct AttitudeAidConfig {
  // Estimate a slowly varying roll/pitch correction from the images: under
  // translation the floor's tilt is observable in the inter-frame motion field.
  bool estimate_tilt_correction = true;
  // Per axis. The real log's error reaches 4.5 degrees (DS1's correction
  // peaks at 5.0 / 4.7): 0.08 rad (4.6) clipped it on 8 frames and cost DS1
  // 0.5 cm of ATE.
  double tilt_correction_max_rad = 0.12;
  // Random walk of the attitude error: the real sFly log's onboard roll/pitch
  // error changes by 0.4, 0.9, 1.3, 1.8 degrees rms per axis over 0.25, 1, 2,
  // 4 s (0.014-0.016 rad/sqrt(s); std 1.3 degrees about a -2.3/-1.7 degree mean).
  double tilt_process_sigma_rad_per_s = 0.015;
  // Give each frame its own correction (tilt_estimator.hpp): the change of
  // the fed error between two frames is measured from the images and taken
  // out of the increment. False (shared): both frames of a pair are corrected
  // alike, the change is left in (docs/vo.md has both).
  bool tilt_per_frame = true;
  // A pair's step on the common error, and on its change, claims a variance
  // from the fit residual; multiplied by these. Per-frame mode was best with
  // the claimed variances (1, 1; docs/vo.md). Shared mode needed 50 on the
  // common step: its steps held the fed error's change between the frames,
  // correlated from pair to pair (50 ~ (0.015 / 0.002)^2, the walk at which
  // its tilt error was least with the claimed variance).
  double tilt_step_variance_inflation = 1.0;
  double tilt_change_variance_inflation = 1.0;
  // Per-frame mode: the least match noise the tilt step's information
  // assumes is this over the frame's texture SNR (Quality::texture_snr), in
  // image pixels: a tracker's position noise goes as the image noise over the
  // texture. So the information is the pair's geometry over the noise the
  // image allows, not how well its points happen to fit: with the fit's
  // residual alone the correction claimed 3-20 times its precision on poor
  // floors (SNR about 5: 0.24 px) and about right on DS1 (SNR about 39:
  // 0.03 px, under its fit's). docs/vo.md, "Turns on the spot".
  double tilt_match_noise_px_snr = 1.3;
  // Fuse gyro yaw increments (FrameInput gyro fields) with the visual ones.
  bool use_gyro_yaw = true;
  double gyro_scale_initial = 1.0;
  bool estimate_gyro_scale = true;
  double gyro_yaw_sigma_rad_per_s = 0.01;        // gyro increment noise
};

struct HealthConfig {
  double min_mean_intensity = 8.0;   // below: image_too_dark
  // Texture (image_health.hpp: block second differences with the frame's own
  // noise taken out, grey levels) and its ratio to the noise's share of the
  // same measure; below either: textureless.
  // (Flat noisy floors read up to ~0.3 in snr, textured ones from ~1.5 when
  // their contrast is the noise's.)
  double min_texture = 0.5;
  double min_texture_snr = 0.8;
  int min_tracked = 12;
  int min_inliers = 8;
  double min_inlier_ratio = 0.35;
  double max_residual_px = 2.5;      // RMS inlier residual, as an image distance
  double max_speed_m_s = 5.0;        // larger increments are a jump
  double max_yaw_rate_rad_s = 4.0;
  double max_frame_gap_s = 0.5;      // longer gaps restart tracking (no increment)
};

struct OdometerConfig {
  OutlierModel outlier_model = OutlierModel::ground_motion_2pt;
  MotionSolver solver = MotionSolver::closed_form_rigid;
  FeatureConfig features{};
  TrackerConfig tracker{};
  MsacConfig msac{};
  LmConfig lm{};
  FilterConfig filter{};
  AttitudeAidConfig aid{};
  HealthConfig health{};

  // The default: fast and robust (grid features kept between frames, 2-point MSAC,
  // closed-form solve, tilt and gyro aids).
  static OdometerConfig defaults() { return OdometerConfig{}; }
  // What the paper describes, plainly: detection every frame, 21x21 windows,
  // 3 levels, homography MSAC, linear LS + LM, no aids, filtered increments.
  static OdometerConfig paper_plain();
  // The defaults as they were before the per-frame tilt (docs/vo.md): one
  // roll/pitch correction shared by both frames of a pair, yaw floor 0.004 rad.
  static OdometerConfig shared_tilt();
};

// One camera frame with the attitude and height already interpolated to its time.
struct FrameInput {
  TimeNs t = 0;                  // time the image was exposed
  cv::Mat image;                 // 8-bit grey, width x height of the model; shared, not copied
  double roll = 0.0;             // rad, R_WB = Rz(yaw) Ry(pitch) Rx(roll)
  double pitch = 0.0;            // rad
  std::optional<double> yaw;     // rad; fed in ground-truth mode, empty in onboard mode
  double height = 0.0;           // m, body origin above the floor
  // Body angular rate at the frame time (rad/s, B frame), if an IMU is there.
  std::optional<Eigen::Vector3d> gyro_rate;
  // Gyro rotation integrated since the previous frame: R_{B(k-1)}^{B(k)} such
  // that R_WB(k) = R_WB(k-1) * gyro_delta. Preferred over gyro_rate when given.
  std::optional<Eigen::Quaterniond> gyro_delta;
};

enum class NoMeasurementReason : std::uint8_t {
  none = 0,            // valid measurement
  first_frame,         // tracking (re)started; pose held
  bad_input,           // wrong size/type, non-finite attitude or height, time not increasing
  image_too_dark,      // black or nearly black frame
  textureless,         // not enough intensity structure to track
  too_few_tracks,
  too_few_inliers,
  low_inlier_ratio,
  high_residual,
  degenerate_geometry, // rays do not meet the floor, solver ill-conditioned
  motion_jump,         // increment beyond the physical limits
  frame_gap,           // too long since the previous frame; tracking restarted
};

const char* to_string(NoMeasurementReason r);

struct Quality {
  int detected = 0;          // features newly detected on this frame
  int tracked = 0;           // matches that survived tracking checks
  int inliers = 0;           // matches kept by MSAC
  double inlier_ratio = 0.0; // inliers / tracked
  double residual_px = 0.0;  // RMS inlier residual of the motion fit, image distance
  double residual_m = 0.0;   // RMS inlier residual of the motion fit on the floor
  double texture = 0.0;      // structure above the noise at the tracker's scale, grey levels (image_health.hpp)
  double noise = 0.0;        // pixel noise sigma estimated from the frame, grey levels
  double texture_snr = 0.0;  // texture over what the noise alone gives
  double mean_intensity = 0.0;
  double cell_coverage = 0.0;  // fraction of grid cells holding a track
  // Onboard-mode aids (0 when unused).
  double tilt_correction_roll = 0.0;   // rad, added to the fed roll
  double tilt_correction_pitch = 0.0;  // rad, added to the fed pitch
  double tilt_sigma_roll = 0.0;        // rad, the correction's standard deviation
  double tilt_sigma_pitch = 0.0;
  double gyro_scale = 0.0;             // estimated gyro yaw scale (true/measured)
  double yaw_innovation = 0.0;         // visual minus gyro yaw increment, rad
  double scale_change = 0.0;           // relative scale taken out of the new frame (height noise)
};

// Per-stage wall-clock durations of this call, ns.
struct StageTimings {
  std::int64_t detect = 0, track = 0, undistort = 0, outliers = 0, solve = 0, filter = 0,
               total = 0;
};

struct OdometerOutput {
  bool valid = false;                    // this frame gave a motion measurement
  NoMeasurementReason reason = NoMeasurementReason::first_frame;
  TimeNs t = 0;
  double x = 0.0, y = 0.0, z = 0.0;      // body position in W (z = fed height), m
  double yaw = 0.0;                      // rad; the fed yaw when given
  double vx = 0.0, vy = 0.0, vyaw = 0.0; // filtered velocity in W, m/s, rad/s
  double dx = 0.0, dy = 0.0, dyaw = 0.0; // this frame's measured increment, W, m and rad
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();           // pose (x, y, yaw)
  Eigen::Matrix3d increment_covariance = Eigen::Matrix3d::Zero(); // (dx, dy, dyaw)
  Quality quality{};
  StageTimings timings_ns{};
};

struct Pose2 {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

class GroundPlaneOdometer {
 public:
  GroundPlaneOdometer(const CameraModel& camera, const Eigen::Isometry3d& T_BS,
                      const OdometerConfig& config = OdometerConfig::defaults());
  ~GroundPlaneOdometer();
  GroundPlaneOdometer(GroundPlaneOdometer&&) noexcept;
  GroundPlaneOdometer& operator=(GroundPlaneOdometer&&) noexcept;
  GroundPlaneOdometer(const GroundPlaneOdometer&) = delete;
  GroundPlaneOdometer& operator=(const GroundPlaneOdometer&) = delete;

  // One frame in, one output out; frames must come in time order.
  OdometerOutput process(const FrameInput& frame);
  // Forget tracks and filter state; the next frame restarts from this pose.
  void reset(const Pose2& initial = {});

  const OdometerConfig& config() const;
  const CameraModel& camera() const;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace estimation::vo
