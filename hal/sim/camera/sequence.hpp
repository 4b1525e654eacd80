#pragma once
// Plans and renders a ground-camera sequence in the EuRoC-style layout: the
// streams (attitude0, height0, imu0, ground truth) and, per frame, the camera
// poses over the exposure and the sensor effects. Rendering a frame is a
// separate call, so a tool can write PNGs and a test can keep frames in memory.
//
//   DS1: along the real sFly 1LoopDown flight. Vicon pose for rendering and
//        ground truth; the real onboard roll/pitch/yaw as attitude0; the real
//        gyro and accelerometer (as specific force) as imu0; height0 from the
//        Vicon z with small noise. 641 frames at 20 Hz.
//   DS2, DS3: 2 and 3 synthetic loops (1681 and 2401 frames); DS4: hovering
//        within 1 m^3 (2041 frames). Onboard attitude, gyro and height with
//        the error model of synthetic_flight.hpp.
#include <memory>
#include <string>
#include <vector>

#include "hal/replay/dataset.hpp"
#include "hal/sim/camera/floor_renderer.hpp"
#include "hal/sim/camera/synthetic_flight.hpp"

namespace hal::sim::camera {

struct SequenceOptions {
  std::string name = "DS1";      // DS1..DS4
  int frames = 0;                // 0: the paper's count for the name
  int first_frame = 0;           // start this many frame periods into the flight
  double rate_hz = 20.0;
  double scale = 1.0;            // image size factor (tests render small)
  // The ground camera at full size, with its mounting T_BS: the vehicle
  // description's (firmware::sim::simulated_camera); required.
  replay::CameraCalibration camera{};
  std::uint64_t seed = 1;
  // Sensor effects.
  double noise_sigma = 2.0;      // grey levels
  double vignetting = 0.25;
  double exposure_wander = 0.08; // relative, slow
  double blur_ms = 0.0;          // exposure time for motion blur (0: none)
  int blur_samples = 3;
};

// A camera rendering `scale` times as many pixels across (tests render small):
// focal lengths and pixel centres scaled, distortion kept.
PinholeRadtan scaled_camera(const PinholeRadtan& full, double scale);
int paper_frame_count(const std::string& name);  // 641, 1681, 2401, 2041; 0 if unknown

struct FramePlan {
  std::vector<Eigen::Isometry3d> exposure;  // T_WC over the exposure
  SensorEffects effects;
};

struct SequencePlan {
  replay::Dataset dataset;          // frames' paths empty until written
  std::vector<FramePlan> frames;
  PinholeRadtan camera;
};

// DS1 needs the real log (hal::replay::read_sfly of data/sfly); the others do not.
kit::Result<SequencePlan> plan_sequence(const SequenceOptions& options, const replay::Dataset* sfly_log);

}  // namespace hal::sim::camera
