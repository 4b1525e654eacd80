#pragma once
// A recorded or rendered flight as the estimators see it: the camera's
// calibration and frame list, the onboard attitude and height streams, and the
// optional raw IMU and ground truth. Read from an EuRoC-style folder
// (hal/replay/euroc_reader.hpp) or the sFly text format (hal/replay/sfly_reader.hpp);
// docs/datasets.md describes every file.
//
// Frames and units (DESIGN.md): world z up, floor at z = 0; body x forward,
// y left, z up; camera in the OpenCV frame. Angles in rad, lengths in m, time
// in int64 ns.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/replay/result.hpp"
#include "hal/time.hpp"

namespace hal::replay {

enum class DatasetFormat { kEuroc, kSfly };

// Pinhole with radial-tangential distortion, as in EuRoC's sensor.yaml.
struct CameraCalibration {
  int width = 0;
  int height = 0;
  double rate_hz = 0.0;
  double fu = 0.0, fv = 0.0, cu = 0.0, cv = 0.0;
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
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

struct Dataset {
  DatasetFormat format = DatasetFormat::kEuroc;
  std::string root;
  CameraCalibration camera;
  std::vector<FrameRecord> frames;        // increasing t
  std::vector<AttitudeSample> attitude;   // onboard estimate, increasing t
  std::vector<HeightSample> height;       // increasing t
  std::vector<ImuSample> imu;             // optional (empty when absent)
  std::vector<PoseSample> groundtruth;    // optional (empty when absent)
  std::vector<std::string> repairs;       // what the reader fixed in the data, one line each
};

// Reads either format: a folder holding mav0/ (or being mav0/) is EuRoC; a
// folder with imu_<seq>.txt and vicon_<seq>.txt is sFly.
Result<Dataset> load_dataset(const std::string& path);

}  // namespace hal::replay
