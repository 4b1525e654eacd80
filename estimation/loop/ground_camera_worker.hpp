#pragma once
// The ground-camera odometer's side of the estimation loop, for the thread
// that takes the camera's frames: each frame is matched with the attitude,
// the gyro rotation and the height at its exposure time, run through the
// odometer, and its increment goes to the loop's ring as a fusion input.
//
// The odometer may take longer than a loop period (on the Atom), which is
// why it does not run in the loop: the loop only forwards what it drains
// (attitude, IMU, the fused height) into this worker's rings, and fuses the
// increments when they come back, late but inside the fusion's lag.
//
// Threads: one producer (the estimation loop) for the three input rings, one
// consumer (the camera thread) calling process(). No allocation per frame
// beyond what the odometer itself does (its buffers are reused).
#include <array>
#include <cstdint>

#include <opencv2/core.hpp>

#include "estimation/fusion/fusion_types.hpp"
#include "estimation/loop/vo_input.hpp"
#include "estimation/vo/ground_plane_odometer.hpp"
#include "hal/spsc_ring.hpp"

namespace estimation::loop {

using fusion::TimeNs;

struct CameraFrame {
  TimeNs t = 0;   // exposure time (monotonic)
  cv::Mat image;  // 8-bit grey, the camera model's size; a view, not copied
};

struct GroundCameraCounters {
  std::uint64_t frames = 0, processed = 0, valid = 0, waited = 0, dropped_no_attitude = 0, output_full = 0;
};

class GroundCameraWorker {
 public:
  enum class Result : std::uint8_t {
    processed,   // the odometer ran; its increment (or no-measurement) went out
    waiting,     // the attitude has not reached the frame's time yet: call again with the same frame
    dropped,     // no attitude or height around the frame's time: the frame is skipped (the odometer restarts)
  };

  GroundCameraWorker(const vo::CameraModel& camera, const Eigen::Isometry3d& T_BS, const vo::OdometerConfig& config,
                     hal::SpscRing<fusion::OdometryInput>& out);

  // The rings the estimation loop forwards into (LoopOutputs::camera_*).
  hal::SpscRing<fusion::AttitudeInput>& attitude_in() noexcept { return attitude_in_; }
  hal::SpscRing<fusion::ImuInput>& imu_in() noexcept { return imu_in_; }
  hal::SpscRing<fusion::HeightInput>& height_in() noexcept { return height_in_; }

  // From the camera thread.
  Result process(const CameraFrame& frame);
  const GroundCameraCounters& counters() const noexcept { return counters_; }
  // Frames older than this behind the newest attitude are dropped, not waited for.
  static constexpr TimeNs kMaxAttitudeGap = 100'000'000;

 private:
  void take_inputs();
  template <typename T, std::size_t N>
  struct History {
    std::array<T, N> v{};
    std::size_t count = 0, head = 0;  // head: index of the oldest
    void push(const T& x) {
      if (count < N) {
        v[(head + count) % N] = x;
        ++count;
      } else {
        v[head] = x;
        head = (head + 1) % N;
      }
    }
    const T& at(std::size_t i) const { return v[(head + i) % N]; }
  };

  vo::GroundPlaneOdometer odometer_;
  hal::SpscRing<fusion::OdometryInput>& out_;
  hal::SpscRing<fusion::AttitudeInput> attitude_in_{256};
  hal::SpscRing<fusion::ImuInput> imu_in_{512};
  hal::SpscRing<fusion::HeightInput> height_in_{256};
  History<fusion::AttitudeInput, 128> attitude_;
  History<fusion::ImuInput, 256> imu_;
  History<fusion::HeightInput, 128> height_;
  GroundCameraInput convert_;
  TimeNs prev_frame_t_ = -1;
  GroundCameraCounters counters_;
};

}  // namespace estimation::loop
