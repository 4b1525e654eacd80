#pragma once
// A recorded or rendered flight as the estimators see it: the camera's
// calibration and frame list, the onboard attitude and height streams, and the
// optional raw IMU, ground truth, laser scans (scan0), optical-tracker fixes
// (tracker0) and pressure height (baro0). Read from an EuRoC-style folder
// (hal/replay/euroc.hpp) or the sFly text format (hal/replay/sfly.hpp);
// docs/datasets.md describes every file.
//
// Frames and units (DESIGN.md): world z up, floor at z = 0; body x forward,
// y left, z up; camera in the OpenCV frame. Angles in rad, lengths in m, time
// in int64 ns.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/kit/camera_model.hpp"
#include "hal/replay/result.hpp"
#include "hal/time.hpp"

namespace hal::replay {

enum class DatasetFormat { euroc, sfly };

// A camera as EuRoC's sensor.yaml gives it: the project's camera model
// (pinhole + radial-tangential, hal/kit) with its frame rate and mounting.
struct CameraCalibration : hal::kit::CameraModel {
  double rate_hz = 0.0;
  Eigen::Isometry3d T_BS = Eigen::Isometry3d::Identity();  // camera pose in the body frame
};

struct FrameRecord {
  TimeNs t = 0;
  std::string path;  // absolute or relative to the working directory; loaded lazily
};

struct AttitudeSample {  // R_WB = Rz(yaw) Ry(pitch) Rx(roll)
  TimeNs t = 0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
};

struct HeightSample {  // above the floor
  TimeNs t = 0;
  double height = 0.0;
};

struct ImuSample {  // body frame; accel is specific force (+9.81 on z when level and still)
  TimeNs t = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s^2
};

struct PoseSample {  // T_WB
  TimeNs t = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

// One mirror-deflected beam sector of the scanner. Every beam in
// [first_beam, last_beam] travels range_offset inside the scanner-mirror path,
// then along the ray origin_B + s direction_B; the reported range is
// range_offset + s. Maps 1:1 onto estimation::laser::MirrorSector.
struct MirrorBeams {
  int first_beam = 0, last_beam = 0;                        // inclusive beam indices in ScanRecord::ranges
  Eigen::Vector3d origin_B = Eigen::Vector3d::Zero();       // where the deflected ray starts, body frame [m]
  Eigen::Vector3d direction_B = Eigen::Vector3d(0, 0, -1);  // unit, body frame
  double range_offset = 0.0;                                // scanner-to-mirror path included in the reported range [m]
};

struct LaserCalibration {  // scan0/sensor.yaml
  bool present = false;
  Eigen::Isometry3d T_BL = Eigen::Isometry3d::Identity();  // scanner pose in the body frame
  double rate_hz = 10.0;
  int beams = 0;                                  // ranges per scan
  double angle_min = 0.0, angle_increment = 0.0;  // of beam 0, CCW from the scanner's x [rad]
  double min_range = 0.02, max_range = 5.6;       // [m]
  int mirror_count = 0;                           // 0..2
  MirrorBeams mirror[2];
};

struct ScanRecord {  // scan0/data.csv
  TimeNs t = 0;               // time the scan was measured (the renderer: one pose per scan)
  std::vector<float> ranges;  // [m], `beams` of them; NaN where there is no return
};

struct TrackerFix {  // tracker0/data.csv: external optical tracker, via the base station
  TimeNs t = 0;        // when the position was measured
  TimeNs arrival = 0;  // when it reached the vehicle (t + latency), >= t
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // body origin in W [m]
  double sigma = 0.0;                           // 1-sigma per axis [m]
};

struct BaroSample {  // baro0/data.csv: the autopilot's pressure height (drifts)
  TimeNs t = 0;
  double height = 0.0;  // [m], up positive, arbitrary zero
};

struct Dataset {
  DatasetFormat format = DatasetFormat::euroc;
  std::string root;
  CameraCalibration camera;
  std::vector<FrameRecord> frames;        // increasing t
  std::vector<AttitudeSample> attitude;   // onboard estimate, increasing t
  std::vector<HeightSample> height;       // increasing t
  std::vector<ImuSample> imu;             // optional (empty when absent)
  std::vector<PoseSample> groundtruth;    // optional (empty when absent)
  LaserCalibration laser;                 // laser.present == false when scan0 is absent
  std::vector<ScanRecord> scans;          // optional, increasing t
  std::vector<TrackerFix> tracker;        // optional, increasing t
  std::vector<BaroSample> baro;           // optional, increasing t
  std::vector<std::string> repairs;       // what the reader fixed in the data, one line each
};

// How the readers treat the data.
struct ReadOptions {
  // Bridge angle samples no motion can produce (angle_repair.hpp), each repair
  // listed in Dataset::repairs with its count and spans; false: the data as
  // recorded, what a repair would have replaced listed all the same.
  bool repair_angles = true;
};

// Reads either format: a folder holding mav0/ (or being mav0/) is EuRoC; a
// folder with imu_<seq>.txt and vicon_<seq>.txt is sFly.
kit::Result<Dataset> load_dataset(const std::string& path, const ReadOptions& options = {});

// A line for each stream that covers clearly less time than the dataset's
// longest (its first and last time, and the longest's): a replay scored over
// the whole ground truth on a camera that stops early is not what it seems.
// Empty when no stream present leaves more than 10 % of that span, and more
// than a second of it, uncovered.
std::vector<std::string> coverage_warnings(const Dataset& d);

}  // namespace hal::replay
