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

// Turns on the spot, as a hold survey flies them: `lead` frames forward at
// 0.25 m/s, then turns by `turn` rad at about 0.4 rad/s (0.02 rad a 20 Hz
// frame, short ramps in and out) while drifting by `drift` m/s, then `lead`
// frames forward again; repeated `turns` times. The body rolls and pitches
// gently throughout and the height wanders by a few centimetres.
std::vector<SequenceFrame> turn_on_the_spot_flight(int turns = 1, double turn = 1.5707963267948966,
                                                   int lead = 15, double drift = 0.04,
                                                   double rate_hz = 20.0);
// Whether frame k of such a flight is in a turn (yaw rate over 0.2 rad/s).
bool turning(const std::vector<SequenceFrame>& seq, std::size_t k);

// The fed roll/pitch error of an onboard attitude filter, per frame: a bias
// plus a random walk of `walk` rad/sqrt(s) (the real log's: docs/vo.md).
std::vector<Eigen::Vector2d> attitude_error_walk(std::size_t frames, double rate_hz,
                                                 Eigen::Vector2d bias, double walk,
                                                 std::uint64_t seed);

// A poor camera on a poor floor (issue 17): each frame's exposure scaled by
// 1 + flicker * N(0,1) and `noise` grey levels of Gaussian sensor noise added,
// deterministic per frame for a seed. (The floor's low contrast is the
// texture's: procedural_texture(..., contrast).)
std::function<void(int, cv::Mat&)> poor_camera(double flicker, double noise, std::uint64_t seed);

struct RunOptions {
  bool feed_yaw = true;
  double roll_bias = 0.0, pitch_bias = 0.0;  // added to the fed attitude (onboard mode)
  bool feed_gyro = false;
  double gyro_scale = 1.0;                   // measured = scale * true
  double gyro_bias_z = 0.0;
  // Per-frame roll/pitch error added to the fed attitude (on top of the biases).
  std::vector<Eigen::Vector2d> attitude_error;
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
