#pragma once
// What the fusion takes in and gives out: plain value types, in SI units and
// the frames of DESIGN.md (world W z up, floor at z = 0; body B x forward,
// y left, z up; R_WB = Rz(yaw) Ry(pitch) Rx(roll)). Time is int64 ns on the
// vehicle's monotonic clock; every input carries the time it was measured.
//
// Platform-free: the estimation loop converts the drivers' samples and the
// odometers' outputs into these.
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "estimation/laser/scan_points.hpp"

namespace estimation::fusion {

using TimeNs = std::int64_t;

// The sources the fusion can select among. The order is the order of the
// status array in FusedEstimate.
enum class Source : std::uint8_t {
  ground_camera,  // visual odometer on the bottom camera: x, y, yaw increments
  laser,          // scan-matching laser odometer: x, y, yaw increments
  mirror_height,  // the laser's two mirror-deflected beam sectors: height above the floor
  baro,           // the autopilot's pressure height: height plus a slowly drifting offset
  rangefinder,    // a downward range sensor on the CAN bus (optional)
  tracker,        // the external optical tracker via the base station: absolute position
};
inline constexpr int kSourceCount = 6;
const char* to_string(Source s);

// Why a source is not in use (none: it is in use).
enum class OutReason : std::uint8_t {
  none = 0,
  disabled,          // switched off by configuration
  never_seen,        // no sample since start
  timeout,           // no sample for longer than the source's timeout
  reported_invalid,  // the source says its samples are not measurements (see detail)
  innovation,        // its samples disagree with the other sources (innovation test)
  holdoff,           // healthy again, waiting out the hold-off before it is taken back
};
const char* to_string(OutReason r);

// The autopilot's attitude estimate (its roll and pitch are used; its yaw
// only to start, since a compass is not to be trusted in a steel hold).
struct AttitudeInput {
  TimeNs t = 0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  // [rad]
};

// Body-frame gyro rates and specific force (reads +9.81 on z, level and still).
struct ImuInput {
  TimeNs t = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // [rad/s]
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // [m/s^2]
};

// A height reading: pressure height (arbitrary zero) or range-derived height
// above the floor, depending on the source it is pushed as.
struct HeightInput {
  TimeNs t = 0;
  double height = 0.0;  // [m]
  bool valid = true;    // false: the sensor reported no measurement (detail says why)
  std::uint8_t detail = 0;
};

// One relative-motion measurement of an odometer: the body's planar motion
// between its previous output (t_prev) and this one, expressed in the level
// body frame at t_prev (x forward, y left). Independent of the odometer's
// own world frame, so odometers that started in different places agree.
struct OdometryInput {
  TimeNs t = 0;
  TimeNs t_prev = 0;    // the output this increment starts from (when valid)
  bool valid = false;   // false: no measurement (detail holds the odometer's reason code)
  bool restart = false; // not valid, but not a failure either: the odometer (re)started here
  bool chain_start = true;  // a later increment may start from this output
  std::uint8_t detail = 0;
  double dx = 0.0, dy = 0.0, dyaw = 0.0;  // [m], [rad]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of (dx, dy, dyaw)
};

// A laser scan as it reaches the estimators (the loop copies the driver's
// scan into this fixed-size record; no allocation).
struct ScanInput {
  TimeNs t = 0;
  int count = 0;                 // beams in `ranges`
  double angle_min = 0.0;        // [rad] of beam 0, CCW from the scanner's x
  double angle_increment = 0.0;  // [rad]
  std::array<float, laser::kMaxBeams> ranges{};  // [m]; NaN, <= 0: no return
};

// An absolute position fix from the optical tracker, measured at t, received
// later (the fusion's lag must cover that latency).
struct TrackerInput {
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // body origin in W [m]
  double sigma = 0.01;                          // [m] per axis, 1 sigma
};

// An input that contradicts itself or the other sources, refused with the
// reason (to_string says it in words; the replay and the status lines print it).
enum class InputFault : std::uint8_t {
  none = 0,
  // The accelerometer reads about -g on z: gravity (the sFly logs' sign),
  // not the specific force the fusion takes (+g on z, level and still; a
  // multirotor's thrust never points down). Its samples would drive the
  // height away at 2 g.
  accel_sign,
  // The gyro's integral of roll and pitch disagrees with the attitude stream
  // (wrong units, sign or axes).
  gyro_attitude,
  // A floor-seeing height metres away from the height the other height
  // sources hold: never fused, never re-anchored on.
  height_contradicts,
};
const char* to_string(InputFault f);

struct InputChecks {
  InputFault imu = InputFault::none;  // why IMU samples are being refused now (none: they are used)
  std::uint64_t imu_refused = 0;      // IMU samples refused for a fault
  std::uint32_t faults_seen = 0;      // bit (1 << fault) for every fault seen since start
  std::uint64_t heights_contradicting = 0;  // floor-seeing readings refused as height_contradicts
  // Floor-seeing readings that stepped by an obstacle's height (a plate on
  // the floor) while the prediction said the vehicle did not move: taken as a
  // change of the floor under that source, not of the height (SourceStatus::floor_level).
  std::uint64_t floor_steps = 0;
};

struct SourceStatus {
  bool enabled = true;
  bool active = false;           // its measurements are being fused
  OutReason reason = OutReason::never_seen;
  std::uint8_t detail = 0;       // the source's own reason code for reported_invalid
  double score = 0.0;            // 0..1, recent fraction of samples that were good
  TimeNs last_sample = 0;        // measurement time of the last sample seen
  TimeNs last_used = 0;          // ... of the last one fused
  std::uint64_t samples = 0;
  std::uint64_t used = 0;
  std::uint64_t invalid = 0;     // samples the source itself marked invalid
  std::uint64_t rejected = 0;    // samples the innovation test refused
  std::uint64_t dropouts = 0;    // times the source was taken out
  double last_nis = 0.0;         // normalised innovation squared of its last sample
  // Mean NIS over the tested samples (its expected value is the measurement's
  // dimension when the source's covariance is honest: the calibration check).
  double mean_nis = 0.0;
  std::uint64_t tested = 0;
  // Floor-seeing sources: the level of what is under it above the floor the
  // height is measured from (a plate: its height), and the steps taken.
  double floor_level = 0.0;  // [m]
  std::uint64_t floor_steps = 0;
};

// The estimate the fusion publishes every step.
struct FusedEstimate {
  TimeNs t = 0;         // the time the estimate is for (the step's now, predicted forward)
  TimeNs t_filter = 0;  // the filter's own time (now minus the lag): everything up to it is fused
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // W [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // W [m/s]
  double roll = 0.0, pitch = 0.0, yaw = 0.0;           // [rad]; roll, pitch are the autopilot's
  // Covariance of (x, y, z, vx, vy, vz, yaw) at t_filter, grown by the forward prediction.
  Eigen::Matrix<double, 7, 7> covariance = Eigen::Matrix<double, 7, 7>::Zero();
  // A horizontal source is active and the uncertainty is bounded, and the
  // vertical channel is sound (vertical_valid): a height run away makes the
  // whole estimate invalid, whatever x-y says.
  bool position_valid = false;
  bool height_valid = false;    // a height source is active and the vertical channel is sound
  // Height and vertical velocity sigma bounded, and the height sources not
  // all refusing the estimate's height.
  bool vertical_valid = false;
  double position_sigma = 0.0;  // 1 sigma horizontal [m]
  double height_above_floor = 0.0;  // z, [m]
  // Incremented when an update moved the position by more than the configured
  // threshold in one step (a re-anchoring on the tracker): reset_delta is the move.
  std::uint32_t reset_count = 0;
  Eigen::Vector3d reset_delta = Eigen::Vector3d::Zero();
  std::array<SourceStatus, kSourceCount> sources{};
  // Inputs that arrived after the filter had passed their time (later than the lag).
  std::uint64_t late_inputs = 0;
  // Inputs lost because an input queue was full.
  std::uint64_t overflowed_inputs = 0;
  // Inputs refused as malformed (and steps with a time going backwards).
  std::uint64_t invalid_inputs = 0;
  bool imu_ok = false;  // the prediction had IMU samples (else: constant velocity)
  InputChecks checks;
};

}  // namespace estimation::fusion
