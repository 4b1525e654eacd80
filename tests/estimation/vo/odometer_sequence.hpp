#pragma once
// Test helper: a short rendered flight over a textured floor with exact
// ground truth, and a runner that feeds it to the odometer.
#include <functional>
#include <optional>
#include <vector>

#include "estimation/vo/ground_plane_odometer.hpp"
#include "tests/estimation/vo/synthetic_floor.hpp"

namespace estimation::vo::testing {

struct SequenceFrame {
  TimeNs t = 0;
  BodyPose truth;
  Eigen::Vector3d gyro_rate = Eigen::Vector3d::Zero();  // body rate at t (exact)
};

// A smooth flight: forward drift with a turn, rolling, pitching, height changes.
std::vector<SequenceFrame> smooth_flight(int frames, double rate_hz = 20.0, double speed = 0.25);

struct RunOptions {
  bool feed_yaw = true;
  double roll_bias = 0.0, pitch_bias = 0.0;  // added to the fed attitude (onboard mode)
  bool feed_gyro = false;
  double gyro_scale = 1.0;                   // measured = scale * true
  double gyro_bias_z = 0.0;
  // Replace frame k's image (black frame, teleport, ...): called with the rendered image.
  std::function<void(int, cv::Mat&)> tamper;
};

struct RunResult {
  std::vector<OdometerOutput> out;
  double final_pos_err = 0.0;   // m
  double final_yaw_err = 0.0;   // rad
  double max_pos_err = 0.0;
  double path_length = 0.0;
  int valid = 0;
};

RunResult run_sequence(const CameraModel& cam, const Eigen::Isometry3d& T_BS,
                       FloorRenderer& renderer, const std::vector<SequenceFrame>& seq,
                       const OdometerConfig& cfg, const RunOptions& opt);

}  // namespace estimation::vo::testing
