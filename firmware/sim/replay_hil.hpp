#pragma once
// Replay with mocked drivers (DESIGN.md's second use of the HAL): a recorded
// or rendered dataset's streams played through the same device emulators the
// hardware-in-the-loop flight uses, into the flight image's topology, on one
// lockstep schedule of virtual time.
//
//   scan0      -> the URG emulator: each scan it sends is the dataset's scan
//                 nearest its send time, in millimetres (SCIP 2.0 bytes to the
//                 real UrgDriver over a 12 Mbit/s SerialLink)
//   attitude0, imu0, baro0 -> the AscTec emulator: each poll answered with the
//                 attitude and pressure height interpolated at the poll's time
//                 and the latest IMU sample (LL frames at 57600 baud to the real
//                 AscTecLink)
//   cam0       -> the V4L2 emulator: each capture is the dataset frame nearest
//                 its time (read from its PNG), to the real UeyeCamera driver
//                 and the ground-camera odometer
//   tracker0   -> the base station's side of the topology (tracker_in), at
//                 each fix's arrival time
// No mission flies: the control loop runs idle; the fused estimate is scored
// against the ground truth as fusion_replay scores its own.
//
// It does not agree with fusion_replay to the bit, and cannot: the drivers
// stamp what they receive with their own receive times (the wire's 57600 baud
// and the URG's sweep instead of fusion_replay's fixed latencies), the AscTec
// emulator reports at the driver's poll rate (40 Hz) what the dataset gives
// at its own rate, in the LL's units (0.001 deg, mg, mm), the URG reports
// millimetres, and the camera captures on its own clock (a frame's stamp may
// be the capture time, up to half a frame from the dataset's). The tolerance
// test (tests/firmware/sim/replay_hil_test.cpp) states the bound.
#include <cstdint>
#include <functional>
#include <string>

#include "firmware/tools/fusion_replay_run.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/kit/result.hpp"
#include "hal/replay/dataset.hpp"

namespace firmware::sim {

struct ReplayHilOptions {
  tools::FusionSources sources;  // the same switches as fusion_replay
  VehicleDescription vehicle = builtin_vehicle();
  // Called every simulated second with the seconds done and the total.
  std::function<void(double, double)> progress;
};

struct ReplayHilReport {
  tools::FusionReplayReport fusion;  // scored like fusion_replay's
  std::uint64_t scans_sent = 0;      // by the URG emulator
  std::uint64_t scans_published = 0; // by the URG driver
  std::uint64_t autopilot_frames = 0;
  std::uint64_t frames_captured = 0;   // by the V4L2 emulator
  // Captures served black because the recorded frame could not be read or is
  // not the camera's size, and the first such frame's file and why.
  std::uint64_t frames_unusable = 0;
  std::string first_unusable;
  std::uint64_t frames_processed = 0;  // by the ground-camera odometer
  std::uint64_t tracker_fixes = 0;
  double wall_s = 0;
};

// The dataset needs attitude0 and ground truth; scan0, imu0, baro0 (else the
// height stream), cam0 and tracker0 are used when present and switched on.
hal::kit::Result<ReplayHilReport> run_replay_hil(const hal::replay::Dataset& d, const ReplayHilOptions& options);

}  // namespace firmware::sim
