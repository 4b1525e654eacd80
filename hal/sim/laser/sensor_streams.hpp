#pragma once
// The streams a rendered dataset gets beside the camera's: laser scans of a
// generated cargo hold (scan0), fixes of the external optical tracker as the
// base station relays them (tracker0), and the autopilot's pressure height
// (baro0), all made from the dataset's ground truth and deterministic for a
// seed. docs/datasets.md describes the files and the error models.
//
//   scan0:    10 Hz, the pose of each scan interpolated from the ground truth
//             (laser_scanner.hpp for the scanner, cargo_hold.hpp for the hold).
//   tracker0: 10 Hz, the true body origin + Gaussian noise (sigma 5 mm per
//             axis), latency uniform in 60-100 ms (arrivals kept in order, as
//             one link delivers them), lost packets (2 %) and occlusions (3
//             a minute, 0.3-1.5 s each). No outliers: tests inject those.
//   baro0:    50 Hz, true z + an arbitrary zero (uniform in +-1 m) + a
//             random-walk bias (5 cm after a minute, 1 sigma) + white noise
//             (3 cm).
#include <cstdint>
#include <vector>

#include "hal/replay/dataset.hpp"
#include "hal/sim/laser/cargo_hold.hpp"
#include "hal/sim/laser/laser_scanner.hpp"

namespace hal::sim::laser {

struct TrackerSpec {
  double rate_hz = 10.0;
  double sigma = 0.005;                               // [m] per axis, also written as each fix's sigma
  double latency_min_s = 0.060, latency_max_s = 0.100;
  double packet_loss = 0.02;                          // probability a fix is lost on the link
  double occlusions_per_minute = 3.0;
  double occlusion_min_s = 0.3, occlusion_max_s = 1.5;
};

struct TrackerStats {
  int fixes = 0;
  int lost_packets = 0;
  int occlusions = 0;
  int occluded_fixes = 0;
  double mean_latency_s = 0.0;
};

struct BaroSpec {
  double rate_hz = 50.0;
  double noise = 0.03;          // [m] white, 1 sigma
  double drift = 0.05;          // [m] random-walk bias after one minute, 1 sigma
  double zero_range = 1.0;      // the zero is off by uniform(-zero_range, zero_range) [m]
};

struct BaroStats {
  int samples = 0;
  double zero_offset = 0.0;     // [m]
  double final_bias = 0.0;      // [m] random-walk part at the end
  double max_abs_bias = 0.0;    // [m]
};

struct SensorStreamsSpec {
  bool scans = true, tracker = true, baro = true;
  std::uint64_t seed = 1;
  double scan_phase_s = 0.023;  // first scan this long after the first frame (the scanner is not synchronised)
  HoldSpec hold;                // hold.seed is overwritten by `seed`
  // The scanner to simulate (the vehicle description's:
  // firmware::sim::simulated_urg); required when scans is on. Its noise is `scanner`.
  ScannerModel urg{};
  ScannerNoise scanner;
  TrackerSpec tracker_spec;
  BaroSpec baro_spec;
};

struct SensorStreamsReport {
  CargoHold hold;
  int scans = 0;
  double measured_fraction = 0.0;  // returns / measured steps, over all scans
  int mirror_readings = 0;         // mirror-beam returns, over all scans
  TrackerStats tracker;
  BaroStats baro;
};

// Times t0 + k period, k = 0.. while <= t1.
std::vector<replay::TrackerFix> render_tracker(const std::vector<replay::PoseSample>& groundtruth, TimeNs t0,
                                               TimeNs t1, const TrackerSpec& spec, std::uint64_t seed,
                                               TrackerStats* stats = nullptr);
std::vector<replay::BaroSample> render_baro(const std::vector<replay::PoseSample>& groundtruth, TimeNs t0, TimeNs t1,
                                            const BaroSpec& spec, std::uint64_t seed, BaroStats* stats = nullptr);

// Adds the streams to `d` (its ground truth and, for the span, its frames:
// from the first to the last frame; without frames the ground truth's span).
// Sets d.laser (present) when scans are on.
kit::Result<SensorStreamsReport> add_sensor_streams(replay::Dataset& d, const SensorStreamsSpec& spec);

}  // namespace hal::sim::laser
