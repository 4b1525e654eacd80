#pragma once
// The fixed-rate estimation loop: drains the drivers' rings, hands every
// sample to the fusion (and to the estimator log), steps the fusion, and
// publishes the estimate through latest-value buffers to the control loop
// and to telemetry.
//
// step() is the body of one cycle of a hal::RateExecutive. It neither
// allocates, nor locks, nor blocks (tests/estimation/loop proves it with an
// allocation counter): rings are drained without waiting, the log is handed
// over in fixed blocks, a full log ring drops a block and counts it.
//
// Sample conversions (driver type -> fusion input) are the free functions
// below, so the tools that replay datasets use exactly what the vehicle uses.
#include <atomic>
#include <cstdint>

#include "estimation/fusion/fusion_core.hpp"
#include "estimation/loop/estimator_log.hpp"
#include "hal/msg/autopilot.hpp"
#include "hal/msg/can_sensors.hpp"
#include "hal/msg/estimate.hpp"
#include "hal/msg/laser_scan.hpp"
#include "hal/rate_executive.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/triple_buffer.hpp"

namespace estimation::loop {

// Where the loop's inputs come from (any may be absent).
struct LoopSources {
  hal::SpscRing<msg::AttitudeSample>* attitude = nullptr;
  hal::SpscRing<msg::ImuSample>* imu = nullptr;
  hal::SpscRing<msg::HeightSample>* baro = nullptr;
  // From the laser worker's thread (LaserOdometryWorker): the laser
  // odometer's increments; the scans themselves go from the driver to it.
  hal::SpscRing<fusion::OdometryInput>* laser = nullptr;
  hal::SpscRing<fusion::OdometryInput>* ground_camera = nullptr;  // from the odometer's thread
  hal::SpscRing<msg::RangeSample>* range = nullptr;
  hal::SpscRing<fusion::TrackerInput>* tracker = nullptr;        // from the base-station link
  hal::SpscRing<fusion::HeightInput>* mirror_height = nullptr;   // from the laser worker's thread
};

// Where the loop's outputs go.
struct LoopOutputs {
  hal::TripleBuffer<msg::VehicleEstimate>* control = nullptr;
  hal::TripleBuffer<fusion::FusedEstimate>* telemetry = nullptr;  // with the health report
  hal::SpscRing<LogBlock>* log = nullptr;                          // to the log writer thread
  // To the camera odometer's thread (GroundCameraWorker): what it needs at
  // each exposure time, forwarded as it is drained; the height is the fused one.
  hal::SpscRing<fusion::AttitudeInput>* camera_attitude = nullptr;
  hal::SpscRing<fusion::ImuInput>* camera_imu = nullptr;
  hal::SpscRing<fusion::HeightInput>* camera_height = nullptr;
  // To the laser worker's thread: the attitude, for each scan's time.
  hal::SpscRing<fusion::AttitudeInput>* laser_attitude = nullptr;
};

struct LoopCounters {
  std::uint64_t cycles = 0;
  std::uint64_t samples = 0;
  std::uint64_t log_blocks = 0;
  std::uint64_t log_blocks_dropped = 0;  // the writer fell behind: the log has a gap
  std::uint64_t camera_forward_dropped = 0;  // the camera thread fell behind
  std::uint64_t laser_forward_dropped = 0;   // the laser thread fell behind
};

fusion::AttitudeInput to_fusion(const msg::AttitudeSample& s);
fusion::ImuInput to_fusion(const msg::ImuSample& s);
fusion::HeightInput to_fusion(const msg::HeightSample& s);
fusion::HeightInput to_fusion(const msg::RangeSample& s);
// A scan is stamped at its middle beam (the URG sweeps for 100 ms). The
// laser worker converts the driver's scans with it.
void to_fusion(const msg::LaserScan& s, fusion::ScanInput& out);
msg::VehicleEstimate to_control(const fusion::FusedEstimate& e);

class EstimationLoop {
 public:
  static constexpr std::uint64_t kFlushEveryCycles = 10;

  EstimationLoop(const fusion::FusionConfig& config, LoopSources sources, LoopOutputs outputs);

  // Sets the start pose and velocity (logged like every input).
  void initialise(TimeNs t, const Eigen::Vector3d& position, double yaw,
                  const Eigen::Vector3d& velocity = Eigen::Vector3d::Zero());
  // One cycle: drain, fuse, publish.
  void step(const hal::Tick& tick);
  // Hands a partly filled log block to the writer (at stop).
  void flush_log();

  const fusion::FusionCore& core() const noexcept { return core_; }
  const LoopCounters& counters() const noexcept { return counters_; }

 private:
  void log(const Record& r);
  template <typename T, typename F>
  void drain(hal::SpscRing<T>* ring, F&& f);

  fusion::FusionCore core_;
  LoopSources in_;
  LoopOutputs out_;
  LoopCounters counters_;
  LogBlock block_;
  Record record_;  // encoding buffer
};

}  // namespace estimation::loop
