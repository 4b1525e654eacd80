#pragma once
// The simulated vehicle's sensors, made from its truth and handed to the
// estimation loop as the drivers would: driver-typed samples pushed into the
// loop's SPSC rings when they would have arrived (measurement time plus the
// link's latency).
//
//   autopilot (drivers::asctec): attitude + IMU at 100 Hz, 2 ms late. The IMU
//     and attitude are hal::sim::AutopilotSensors' models of the truth.
//   pressure height (msg::HeightSample): 50 Hz, BaroSpec's model
//     (arbitrary zero, random-walk bias, white noise), 5 ms late.
//   URG-04LX (msg::LaserScan): 10 Hz, hal/sim/laser's scanner in a
//     CargoHold whose walls are the simulated hold's box (web frames, pillars,
//     clutter, plates under the flight path), delivered 60 ms after the middle
//     of the sweep. The URG reaches 5.6 m: in the middle of a 20 x 15 m hold
//     the walls are out of range and the laser odometer has nothing to match
//     (the fusion then reports the laser out, reported_invalid); the two
//     mirror sectors look at the floor and give heights everywhere below 5.5 m.
//   optical tracker (fusion::TrackerInput): 10 Hz, TrackerSpec's model
//     (sigma 5 mm, 60-100 ms latency, lost packets, occlusions).
//   ground camera: not simulated here (see firmware/README.md).
//
// Deterministic for a seed, on every platform (hal/kit/random.hpp, as the
// simulated vehicle). The scanner's model allocates one vector per scan
// (hal/sim/laser); everything else is fixed-size. This is the simulated
// world, not a flight loop.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "estimation/fusion/fusion_core.hpp"
#include "hal/kit/random.hpp"
#include "hal/msg/autopilot.hpp"
#include "hal/msg/laser_scan.hpp"
#include "firmware/sim/sim_description.hpp"
#include "hal/sim/laser/cargo_hold.hpp"
#include "hal/sim/laser/laser_scanner.hpp"
#include "hal/sim/laser/sensor_streams.hpp"
#include "hal/sim/vehicle/autopilot_sensors.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"
#include "hal/spsc_ring.hpp"

namespace firmware::sim {

struct SimSensorsConfig {
  // The autopilot's IMU_CALCDATA.
  double imu_hz = 100.0;
  hal::TimeNs autopilot_latency = 2'000'000;
  // Its noise, biases and attitude errors (the fusion uses the yaw only to start).
  hal::sim::AutopilotSensorParams autopilot;

  bool baro = true;
  hal::sim::laser::BaroSpec baro_spec;
  hal::TimeNs baro_latency = 5'000'000;

  bool laser = true;
  // The URG as the vehicle description has it (mounting, steps, mirrors).
  hal::sim::laser::ScannerModel urg = simulated_urg(builtin_vehicle());
  hal::sim::laser::ScannerNoise scanner;
  // Frames, pillars, clutter and plates (the walls are the vehicle's hold;
  // margin and ceiling are ignored).
  hal::sim::laser::HoldSpec hold;
  hal::TimeNs scan_phase = 23'000'000;     // first scan this long after 0 (not synchronised)
  hal::TimeNs scan_latency = 60'000'000;   // from the middle of the sweep to the reply

  bool tracker = true;
  hal::sim::laser::TrackerSpec tracker_spec;
};

// The estimation loop's input rings, as the drivers and the base-station link fill them.
struct SensorRings {
  hal::SpscRing<msg::AttitudeSample> attitude{256};
  hal::SpscRing<msg::ImuSample> imu{256};
  hal::SpscRing<msg::HeightSample> baro{128};
  hal::SpscRing<msg::LaserScan> scans{8};
  hal::SpscRing<estimation::fusion::TrackerInput> tracker{32};
};

struct SensorStats {
  std::uint64_t imu = 0, baro = 0, scans = 0, tracker_fixes = 0;
  std::uint64_t tracker_lost_packets = 0, tracker_occlusions = 0;
  std::uint64_t scans_unplugged = 0, fixes_lost_by_fault = 0;
  // Over all scans: returns of the horizontal beams (between the mirror
  // sectors) per measured horizontal beam; and scans where fewer than 10 %
  // of them returned (walls out of range).
  double horizontal_return_fraction = 0.0;
  std::uint64_t scans_nearly_empty = 0;
  std::uint64_t mirror_returns = 0;
};

// The URG-04LX of hal/sim/laser as the fusion must be told about it: its
// mounting, the beams between the mirror sectors for the odometer, the
// mirror sectors for the heights (as firmware/tools/fusion_replay_run.cpp's
// fusion_config_for does for a dataset's scan0/sensor.yaml). The ground
// camera and the rangefinder are disabled (not simulated); the laser, the
// mirror heights, the baro and the tracker follow `sensors`.
estimation::fusion::FusionConfig fusion_config_for(const SimSensorsConfig& sensors);

class SimulatedSensors {
 public:
  // `hold`: the vehicle's box; `path`: the planned flight (plates go under it).
  SimulatedSensors(const SimSensorsConfig& config, const hal::sim::HoldParams& hold,
                   const std::vector<Eigen::Vector3d>& path, std::uint64_t seed);

  // Measures every sample due up to `now` (advancing the vehicle to each
  // sample's time, in order), then pushes into the rings whatever has
  // arrived by `now`. The vehicle ends at `now`.
  void run_until(hal::sim::SimulatedVehicle& vehicle, hal::TimeNs now, SensorRings& rings);

  // Faults: the scanner's cable is out (no more scans), the tracker has lost
  // the vehicle (no more fixes).
  void set_laser_unplugged(bool on) noexcept { laser_unplugged_ = on; }
  void set_tracker_lost(bool on) noexcept { tracker_lost_ = on; }

  const hal::sim::laser::CargoHold& hold() const noexcept { return hold_; }
  const hal::sim::laser::ScannerModel& scanner_model() const noexcept { return scanner_.model(); }
  SensorStats stats() const;

 private:
  template <typename T, std::size_t N>
  struct DelayLine {  // samples in flight, in arrival order
    std::array<T, N> item{};
    std::array<hal::TimeNs, N> arrival{};
    std::size_t head = 0, count = 0;
    bool push(const T& v, hal::TimeNs at);
    template <typename F>
    void deliver(hal::TimeNs now, F&& f);
  };

  void sample_autopilot(const hal::sim::TruthState& s, hal::TimeNs t);
  void sample_baro(const hal::sim::TruthState& s, hal::TimeNs t);
  void sample_scan(const hal::sim::TruthState& s, hal::TimeNs t);
  void sample_tracker(const hal::sim::TruthState& s, hal::TimeNs t);

  SimSensorsConfig cfg_;
  hal::sim::laser::CargoHold hold_;
  hal::sim::laser::LaserScanner scanner_;
  // The error models (hal/sim/vehicle/autopilot_sensors.hpp).
  hal::sim::AutopilotSensors autopilot_;
  hal::sim::PressureHeight baro_model_;
  hal::sim::OpticalTracker tracker_model_;
  std::uint64_t scan_seed_;
  std::uint64_t scan_index_ = 0;

  hal::TimeNs imu_period_, baro_period_, scan_period_, tracker_period_;
  hal::TimeNs next_imu_ = 0, next_baro_ = 0, next_scan_, next_tracker_ = 0;

  bool laser_unplugged_ = false, tracker_lost_ = false;

  DelayLine<msg::AttitudeSample, 16> attitude_q_;
  DelayLine<msg::ImuSample, 16> imu_q_;
  DelayLine<msg::HeightSample, 16> baro_q_;
  DelayLine<estimation::fusion::TrackerInput, 16> tracker_q_;
  std::unique_ptr<DelayLine<msg::LaserScan, 4>> scan_q_;  // 9 kB a scan
  std::unique_ptr<msg::LaserScan> scan_buffer_;

  SensorStats stats_;
  std::uint64_t horizontal_returns_ = 0, horizontal_measured_ = 0;
};

}  // namespace firmware::sim
