#pragma once
// The fusion as the estimation loop runs it: inputs pushed as they arrive,
// one estimate out per step.
//
// Ordering and latency: each stream is queued as it arrives; a step fuses,
// in timestamp order across streams, every queued sample older than
// `now - lag`, so a sample that arrives late by up to the lag (the camera
// odometer on the Atom, the tracker through the base station) is fused at
// its own time as if it had been on time. A sample later than that is
// counted and dropped. The published estimate is the filter's, predicted
// forward to `now` with the IMU samples still queued.
//
// The laser odometer and the mirror heights do not run here: a scan match
// takes about a millisecond (up to 13), too long for the loop's cycle. They
// run on the laser worker's thread (fusion/laser_front_end,
// loop/laser_odometry_worker), and their outputs come back as inputs, like
// the camera odometer's: push_laser, push_mirror_height.
//
// Determinism: the outputs depend only on the sequence of push and step
// calls and their arguments; replaying that sequence reproduces them bit for
// bit (tests/estimation/loop proves it through the estimator log).
//
// No allocation after construction; nothing blocks.
#include <array>

#include "estimation/fusion/fixed_queue.hpp"
#include "estimation/fusion/fusion_filter.hpp"
#include "estimation/fusion/fusion_types.hpp"
#include "estimation/fusion/source_health.hpp"
#include "estimation/laser/laser_odometer.hpp"
#include "estimation/laser/mirror_height.hpp"

namespace estimation::fusion {

struct FusionConfig {
  TimeNs lag = 150'000'000;           // how late a sample may arrive and still be fused at its time
  // An IMU sample older than this no longer drives the prediction (then:
  // constant velocity with accel_sigma_no_imu). 200 ms: a gap of a few frames
  // (the AscTec link's replies lost to a bad CRC) is bridged by the last
  // sample, whose specific force changes little in that time; with 50 ms one
  // 60 ms gap added 0.3 m/s to the velocity's sigma and made the position
  // invalid (issue 11's autopilot-link row descended blind).
  TimeNs imu_timeout = 200'000'000;
  FilterNoise noise;
  FilterInitial initial;
  // Where the filter starts when initialise() was not called: at the first
  // fused sample, at this position, with the autopilot's yaw (or initial_yaw).
  Eigen::Vector3d initial_position = Eigen::Vector3d::Zero();
  bool initial_yaw_from_attitude = true;
  double initial_yaw = 0.0;

  std::array<bool, kSourceCount> enabled{true, true, true, true, true, true};
  std::array<HealthConfig, kSourceCount> health = default_health();

  // [m] per scan's combined mirror reading. The readings err by 4.2-4.4 mm
  // rms off the plates on the renders (DS1-DS3), whose scanner is the
  // hardware-in-the-loop URG's model (range noise max(1 cm, 1 % of the
  // range) per beam, 33 beams a sector along one ray, ~1.5 m: 2-3 mm a
  // sector's mean); 1 cm, over twice that, for what neither models (the real
  // URG's per-surface error). Before, 3 cm: the IMU's errors then moved the
  // height by 3-4 cm off the plates, and the readings after a plate's edge
  // held it too loosely (issue 17 part 5). (The 2.5 cm rms of the
  // hardware-in-the-loop URG in docs/fusion.md are the scan matcher's
  // residuals on the walls, metres away, not the mirrors'.)
  // Above 1.5 m it grows with the height (mirror_height_sigma_per_metre
  // times the reading, 2.7 cm at 4 m): the URG's range noise is 1 % of the
  // range there, and the hold's flights at 4 m, fused at 1 cm, moved the
  // height by up to 7 cm (tracker-lost seed 2; 3.8 cm at 3 cm).
  double mirror_height_sigma = 0.01;
  double mirror_height_sigma_per_metre = 0.0067;
  double baro_sigma = 0.10;           // [m]
  double rangefinder_sigma = 0.03;    // [m]
  // Added to every odometry increment's covariance: no odometer is as sure
  // of itself as its own residuals say (1 sigma: m, m, rad).
  // The covariance an odometer reports is multiplied by its scale, then the
  // floor is added, plus a part proportional to the increment (1 sigma per
  // metre moved / per radian turned). Calibrated on data: with honest values
  // a source's mean NIS (SourceStatus::mean_nis) is about 3.
  // The camera odometer's increments err by about 1 mm and 0.00007 rad a
  // frame on the rendered DS1-DS4 since it corrects each frame's roll/pitch
  // (docs/vo.md); it reports 3 mm and 0.0002 rad. 1 mm, 0.3 mrad and 5 % of
  // the distance on top: the best of the models measured on DS1-DS4 with the
  // tracker and without it (docs/fusion.md). (Before, 3 mm, 3 mrad and 30 %:
  // the odometer's increments then erred by 4 mm a frame on DS1.)
  Eigen::Vector3d ground_camera_floor{0.001, 0.001, 0.0003};
  double ground_camera_scale = 1.0;
  double ground_camera_per_metre = 0.05, ground_camera_per_radian = 0.0;
  Eigen::Vector3d laser_floor{0.005, 0.005, 0.004};
  double laser_scale = 1.0;
  double laser_per_metre = 0.0, laser_per_radian = 0.0;
  // While the ground camera is in use, the laser's x-y sigma is multiplied
  // by this (its variance by the square; the yaw's is left). The laser's
  // model above is honest scan by scan (mean squared error over claimed
  // variance 0.3-1.0 on DS1-DS4) and the camera's is not (0.01: 3.4 mm
  // claimed a frame where it errs by 0.2-0.4 mm; the model is kept, the
  // IMU's prediction needs it), so against each other the laser was weighed
  // far too strongly: over 2.5 s the camera's model claims 6.7-10.5 times
  // the camera's actual x-y error, the laser's only 2.0-4.6 times the
  // laser's, and camera + laser lost to the camera alone (issue 17 part 4,
  // docs/fusion.md). 2.5 puts the laser's claim-to-error ratio near the
  // camera's (the ratio of the two ratios is 2.3-3.6 at 2.5 s, 1.9-3.2 at
  // 5 s; over DS3's three loops the camera's error grows like a bias and
  // the laser is worth more: there 1 is best, 2.5 ties the laser alone).
  // Without the camera the laser keeps its honest model: against the IMU
  // and the tracker nothing is inflated, and inflating it there made
  // laser + tracker worse.
  // Off (1) by default: flown in hardware in the loop, 2.5 made the
  // camera + laser estimate worse, not better (tracker-lost row, 10 seeds:
  // x-y rms mean 0.051 -> 0.063 m, largest 0.206 -> 0.365 m, landed within
  // 0.15 m 10 -> 5), so the replays' gain is not a property of the sources
  // but of those renders; docs/fusion.md has both.
  double laser_xy_inflation_with_camera = 1.0;

  // The published estimate is the filter's (at now - lag) predicted forward
  // to now on the IMU; with this, while the ground camera is fused, also
  // through the camera increments already queued, each fused into a copy of
  // the filter as the filter will fuse it later (the filter itself is not
  // touched). Issue 17 part 2: on the replays it is better on every row
  // (DS4 camera alone y 0.45 -> 0.37 cm, yaw 0.09 -> 0.08 deg; every source
  // on, ATE 0.014 / 0.008 / 0.008 / 0.008 -> 0.007 / 0.006 / 0.006 / 0.005
  // m), but flown in hardware in the loop with the camera's model as it is
  // the tracker-lost row was worse (8 seeds, x-y rms mean 0.047 -> 0.068 m,
  // one descend-blind), so it is off by default; with the camera's model
  // calibrated as well the row's mean was better over 12 seeds (0.056 ->
  // 0.045 m) but one landing ran away (docs/fusion.md). It costs the
  // cycle about 30 us on the host (a predicted copy of the filter per IMU
  // sample queued). Off, the published estimate of a sample late by less
  // than the lag is the same as if it had been on time.
  bool publish_through_camera = false;

  // Absolute fixes: a run of this many rejected fixes that agree with each
  // other (within `reanchor_agreement`) means the estimate, not the tracker,
  // is wrong; the position is then moved onto the tracker (a reset).
  int reanchor_after = 5;
  double reanchor_agreement = 0.15;  // [m]
  // The same for the floor-seeing heights (mirrors, rangefinder): a run of
  // this many refused readings that agree (within height_reanchor_agreement)
  // moves the height onto them: the filter's height was wrong, or the floor
  // below changed level (a tank top). Reported as a reset.
  int height_reanchor_after = 10;
  double height_reanchor_agreement = 0.05;  // [m]
  // Obstacles on the floor (plates, clutter) under a floor-seeing source: a
  // reading that steps from the predicted height by more than floor_step_min
  // (and at most floor_step_max) while the filter's height is known to
  // floor_step_max_sigma says the floor under it changed, not the height (the
  // IMU's prediction says nothing moved; the readings' own noise is 4 mm and
  // their innovations off the plates stay under 1.5 cm on the renders). The
  // step is not fused; later readings are fused as reading + floor level, so
  // the height stays where the IMU and the baro keep it. A step back to
  // within floor_step_min of the floor ends it. A level held longer than
  // floor_step_hold is the floor now: the height is re-anchored on it (a
  // reset), as a larger step (a tank top) is at once by the rule above.
  double floor_step_min = 0.02;       // [m]; <= 0: off
  double floor_step_max = 0.25;       // [m]
  double floor_step_max_sigma = 0.05; // [m]
  TimeNs floor_step_hold = 10'000'000'000;
  // A floor-seeing reading this far from the estimate's height while another
  // height source holds that height (fused within height_valid_timeout: the
  // other floor-seeing source, or the baro once its offset is known to
  // max_baro_offset_sigma) contradicts the others: refused
  // (InputFault::height_contradicts), never re-anchored on.
  double height_contradiction = 1.0;  // [m]
  double max_baro_offset_sigma = 0.3; // [m]

  // The vertical channel (FusedEstimate::vertical_valid): its sigmas bounded.
  double max_height_sigma = 1.0;            // [m]
  // 1 m/s: an IMU refused for a fault leaves the constant-velocity model,
  // whose vertical velocity sigma is 0.7-0.9 m/s between the mirror heights
  // while the height holds within centimetres (fusion_core_heights_test).
  double max_vertical_velocity_sigma = 1.0; // [m/s]

  // Input checks. The accelerometer's z, averaged over accel_sign_window,
  // below -accel_sign_fraction g: the sign convention is wrong. The gyro's
  // roll and pitch integral over gyro_check_window against the attitude's
  // change: a window with attitude or gyro motion over gyro_check_min_motion
  // whose disagreement is over gyro_check_ratio of that motion (and over
  // gyro_check_min_error) is bad, and so is one where both turn in yaw by
  // over gyro_check_min_turn in opposite directions; gyro_check_bad_windows
  // bad windows in a row refuse the IMU, as many good ones take it back.
  TimeNs accel_sign_window = 500'000'000;
  double accel_sign_fraction = 0.5;
  TimeNs gyro_check_window = 1'000'000'000;
  double gyro_check_min_motion = 0.05;  // [rad]
  double gyro_check_min_error = 0.05;   // [rad]
  double gyro_check_ratio = 0.5;
  int gyro_check_bad_windows = 3;
  double gyro_check_min_turn = 0.1;  // [rad] a window's yaw turn the two must agree on in sign

  // When the filter starts by itself (no initialise()) its height is unknown.
  double auto_initial_height_sigma = 10.0;  // [m]

  // An update that moves the position by more than this in one step is
  // reported as a reset (reset_count, reset_delta), so the controller can
  // shift its reference instead of chasing the step.
  double reset_threshold = 0.05;  // [m]
  // An absolute source (heights, tracker) taken back after an outage is
  // blended in: its sigma starts at readmit_inflation times the estimate's
  // own sigma and falls back to the source's over readmit_blend, so the
  // estimate walks to it in small steps instead of jumping.
  double readmit_inflation = 3.0;
  TimeNs readmit_blend = 2'000'000'000;
  // Position is valid while a horizontal source was fused within this time
  // and the horizontal sigma is below max_position_sigma, and the velocity is
  // still known (its sigma below max_velocity_sigma): coasting on the IMU
  // through a tracker occlusion is fine while the velocity stays known.
  TimeNs position_valid_timeout = 3'000'000'000;
  double max_position_sigma = 2.0;     // [m]
  // 0.5 m/s (was 0.15): the accelerometer offset's walk (FilterNoise) makes
  // the velocity's sigma pass 0.15 m/s 0.6 s into a coast while the position
  // is known to 6 cm (its sigma; the error 2-5 cm in the HIL flights and the
  // coasting test), and "position lost" made the failsafe descend blind at
  // every tracker occlusion where no odometer worked (issue 11). The
  // position's own sigma says how well it is known (degraded at 0.5 m: the
  // failsafe lands under control).
  double max_velocity_sigma = 0.5;    // [m/s]
  TimeNs height_valid_timeout = 500'000'000;

  // For the laser front end (LaserFrontEnd, on the laser worker's thread).
  laser::LaserOdometerConfig laser_odometer;
  bool mirror_heights = false;  // the scanner has the mirror sectors below
  laser::MirrorHeightConfig mirror;

  // Queue capacities (samples that may wait for the lag, per stream).
  int attitude_capacity = 128, imu_capacity = 256, height_capacity = 64, laser_capacity = 16,
      odometry_capacity = 16, tracker_capacity = 16;

  static std::array<HealthConfig, kSourceCount> default_health();
};

class FusionCore {
 public:
  explicit FusionCore(const FusionConfig& config);

  // Sets the start explicitly (else the first fused sample starts it, see
  // FusionConfig::initial_position). Call before the first step.
  void initialise(TimeNs t, const Eigen::Vector3d& position, double yaw,
                  const Eigen::Vector3d& velocity = Eigen::Vector3d::Zero());

  // Inputs, in any order across streams, each stream in its own time order.
  // Malformed ones (non-finite attitude or IMU, a time that is not a
  // monotonic clock's, a stream going back in time) are refused and counted
  // in FusedEstimate::invalid_inputs.
  void push_attitude(const AttitudeInput& in);
  void push_imu(const ImuInput& in);
  void push_baro(const HeightInput& in);
  void push_rangefinder(const HeightInput& in);  // range along the body's -z [m]
  // The laser odometer's increment of a scan, as LaserFrontEnd makes it
  // (increments run between clone 1's), and the scan's mirror height.
  void push_laser(const OdometryInput& in);
  void push_mirror_height(const HeightInput& in);
  void push_ground_camera(const OdometryInput& in);
  void push_tracker(const TrackerInput& in);

  // Fuses what is older than now - lag and returns the estimate for now.
  const FusedEstimate& step(TimeNs now);
  const FusedEstimate& estimate() const noexcept { return out_; }

  const FusionFilter& filter() const noexcept { return filter_; }
  const FusionConfig& config() const noexcept { return config_; }

 private:
  // Equal times are fused in this order (the mirror height, then the laser:
  // the order they had when the scan was processed here).
  enum Stream : int { kAttitude, kImu, kBaro, kRange, kMirror, kLaser, kCamera, kTracker, kStreams };
  TimeNs head_time(int stream) const;
  template <typename Q, typename T>
  void push_to(Q& q, const T& in, bool well_formed);
  void fuse_head(int stream);
  void predict_to(TimeNs t);
  void ensure_initialised(TimeNs t);
  struct OdometryNoise {
    const Eigen::Vector3d& floor;
    double scale, per_metre, per_radian;
  };
  void fuse_odometry(Source source, int clone, const OdometryInput& in, const OdometryNoise& noise);
  // The increment with the fusion's noise model on its covariance (scale, floor, per metre and radian).
  OdometryInput modelled(Source source, const OdometryInput& in, const OdometryNoise& noise) const;
  void fuse_height(Source source, const HeightInput& in, bool baro, double sigma);
  void fuse_tracker(const TrackerInput& in);
  void record_change(const UpdateResult& r);
  SourceHealth& health(Source s) { return health_[static_cast<std::size_t>(s)]; }
  // The sigma to use for a source's measurement at t: its own, or more while
  // it is being blended back in (state_sigma: the estimate's own sigma there).
  double blended_sigma(Source s, TimeNs t, double sigma, double state_sigma) const;
  double horizontal_sigma() const;
  // Notes when a tested sample brought the source back.
  void note_readmission(Source s, bool was_active, TimeNs t);
  void publish(TimeNs now);

  FusionConfig config_;
  FusionFilter filter_;
  FusionFilter forward_;  // publish(): the filter's copy, carried through the queued camera increments
  std::array<SourceHealth, kSourceCount> health_;

  FixedQueue<AttitudeInput> attitude_q_;
  FixedQueue<ImuInput> imu_q_;
  FixedQueue<HeightInput> baro_q_, range_q_, mirror_q_;
  FixedQueue<OdometryInput> laser_q_, camera_q_;
  FixedQueue<TrackerInput> tracker_q_;

  AttitudeInput attitude_{};
  bool have_attitude_ = false;
  ImuInput imu_{};
  bool have_imu_ = false;
  std::array<TimeNs, FusionFilter::kClones> clone_time_{-1, -1};
  std::array<TimeNs, kSourceCount> readmitted_at_{-1, -1, -1, -1, -1, -1};
  TimeNs last_horizontal_ = -1, last_vertical_ = -1;

  int tracker_rejected_run_ = 0;
  std::array<int, kSourceCount> height_rejected_run_{};
  std::array<double, kSourceCount> height_last_rejected_{};
  std::array<TimeNs, kSourceCount> floor_level_since_{};
  std::array<TimeNs, kSourceCount> height_used_at_{-1, -1, -1, -1, -1, -1};
  std::array<std::uint64_t, kSourceCount> floor_steps_{};
  // Another height source (not `source`) fused within height_valid_timeout
  // holds the estimate's height (the baro only once its offset is known).
  bool other_height_holds(Source source, TimeNs t) const;
  // The input checks (fuse_imu): the accelerometer's z average, the gyro's
  // window against the attitude's.
  bool imu_usable(const ImuInput& in);
  bool vertical_sound(double height_sigma, double vz_sigma) const;
  double accel_z_mean_ = 0.0;
  int accel_samples_ = 0;
  TimeNs gyro_window_start_ = -1;
  double gyro_roll_ = 0.0, gyro_pitch_ = 0.0, gyro_yaw_ = 0.0;  // integral over the window
  double att_roll0_ = 0.0, att_pitch0_ = 0.0, att_yaw0_ = 0.0;  // attitude at the window's start
  // The prediction runs on the IMU now (a step of the floor can be told from motion).
  bool imu_ok_now() const { return have_imu_ && filter_.time() - imu_.t <= config_.imu_timeout; }
  TimeNs last_imu_check_ = -1;
  int gyro_bad_windows_ = 0, gyro_good_windows_ = 0;
  bool gyro_fault_ = false;
  InputChecks checks_{};
  Eigen::Vector3d tracker_last_rejected_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d step_change_ = Eigen::Vector3d::Zero();
  bool step_reset_ = false;
  Eigen::Vector3d step_reset_delta_ = Eigen::Vector3d::Zero();

  std::uint64_t late_ = 0, overflow_ = 0, invalid_ = 0;
  FusedEstimate out_{};
};

}  // namespace estimation::fusion
