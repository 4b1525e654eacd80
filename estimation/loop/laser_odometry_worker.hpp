#pragma once
// The laser's side of the estimation loop, for its own thread: takes the
// scanner driver's scans, matches each with the autopilot's attitude at the
// scan's time, runs the laser odometer and the mirror-height estimator
// (fusion::LaserFrontEnd) and hands the laser increment and the mirror
// height back to the loop through two rings, as fusion inputs.
//
// Why a thread: a scan match takes about 1 ms on the host and up to 13 ms
// (more on the Atom), longer than the loop's 10 ms period allows; the loop
// fuses the outputs when they come back, late but inside the fusion's lag.
//
// The worker owns the scan ring's consumer side (the URG driver produces
// into it): a 1081-beam scan never passes through the loop, which only
// forwards the attitude it drains (LoopOutputs::laser_attitude) and drains
// the worker's outputs (LoopSources::laser, mirror_height). The estimator
// log records those outputs, the fusion's inputs, not the scans.
//
// Which attitude: the latest one at or before the scan's time (what the
// fusion used when the laser ran inside it). A scan waits until an attitude
// at or after its time has come; if it has not by the time the next scan is
// there (the attitude stream is late by a scan period or stopped), the scan
// goes with the newest attitude there is, counted in stale_attitude.
//
// Threads: the loop is the one producer of attitude_in() and the consumer of
// the two output rings; the worker's thread is the consumer of the scan ring
// and attitude_in() and calls process_ready(). Offline (fusion_replay, the
// simulation) the same process_ready() is called after each loop step, so
// the result is deterministic. No allocation and no lock after construction.
#include <array>
#include <cstdint>

#include "hal/msg/laser_scan.hpp"
#include "estimation/fusion/laser_front_end.hpp"
#include "hal/spsc_ring.hpp"

namespace estimation::loop {

using fusion::TimeNs;

struct LaserWorkerCounters {
  std::uint64_t scans = 0;           // taken from the scan ring
  std::uint64_t processed = 0;       // through the front end
  std::uint64_t valid = 0;           // with a valid increment
  std::uint64_t waited = 0;          // calls that found the oldest scan waiting for its attitude
  std::uint64_t stale_attitude = 0;  // processed with an attitude older than the scan (none came in time)
  std::uint64_t invalid_scans = 0;   // malformed (beam count, angles): no outputs
  std::uint64_t output_full = 0;     // an output ring was full: the loop fell behind, the output is lost
};

class LaserOdometryWorker {
 public:
  // The front end's settings and which laser sources are on are the fusion's.
  LaserOdometryWorker(const fusion::FusionConfig& config, hal::SpscRing<msg::LaserScan>& scans,
                      hal::SpscRing<fusion::OdometryInput>& laser_out, hal::SpscRing<fusion::HeightInput>& height_out);

  // The ring the estimation loop forwards the attitude into (LoopOutputs::laser_attitude).
  hal::SpscRing<fusion::AttitudeInput>& attitude_in() noexcept { return attitude_in_; }

  // From the worker's thread: processes every scan whose attitude is there,
  // in order; returns how many. 0: nothing to do (sleep a little).
  int process_ready();

  const LaserWorkerCounters& counters() const noexcept { return counters_; }
  const fusion::LaserFrontEnd& front_end() const noexcept { return front_; }

 private:
  static constexpr std::size_t kHistory = 64;  // 640 ms of attitude at 100 Hz
  void take_attitude();
  bool attitude_at(TimeNs t, fusion::AttitudeInput& out) const;
  void process_pending(const fusion::AttitudeInput& a);
  const fusion::AttitudeInput& history(std::size_t i) const { return history_[(head_ + i) % kHistory]; }

  fusion::LaserFrontEnd front_;
  hal::SpscRing<msg::LaserScan>& scans_;
  hal::SpscRing<fusion::OdometryInput>& laser_out_;
  hal::SpscRing<fusion::HeightInput>& height_out_;
  hal::SpscRing<fusion::AttitudeInput> attitude_in_{256};
  std::array<fusion::AttitudeInput, kHistory> history_{};
  std::size_t count_ = 0, head_ = 0;  // head_: the oldest
  fusion::ScanInput pending_;         // the scan taken from the ring, waiting for its attitude
  bool have_pending_ = false;
  LaserWorkerCounters counters_;
};

}  // namespace estimation::loop
