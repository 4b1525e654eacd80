#pragma once
// Wiring of a closed-loop flight in simulation: the simulated vehicle and hold
// (hal/sim/vehicle), the control loop (mission executive + position
// controller) at 200 Hz on a hal::RateExecutive, all on a VirtualClock.
//
// What the controller flies on (SimFlightConfig::estimator):
//   fusion            the estimation loop (estimation/loop) at 100 Hz on the
//                     same clock, fed by the simulated sensors of
//                     firmware/sim/sim_sensors.hpp (autopilot attitude + IMU,
//                     pressure height, URG scans of the hold with the mirror
//                     heights, optical-tracker fixes) through the drivers'
//                     sample types and rings; its estimate reaches the
//                     controller through a hal::TripleBuffer.
//   truth_plus_noise  the simulated truth plus sensor noise (no estimator).
// Faults can be scheduled (estimate lost or degraded, height lost, autopilot
// or base-station link lost, battery drained, an estimator reset that jumps
// the estimate; with the fusion also the laser unplugged and the tracker
// lost) to exercise the failsafe and the fusion together.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/mission/mission_executive.hpp"
#include "drivers/asctec/asctec_codec.hpp"
#include "control/position/low_level_commander.hpp"
#include "estimation/fusion/fusion_types.hpp"
#include "firmware/sim/sim_sensors.hpp"
#include "hal/kit/result.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"

namespace firmware::sim {

struct Fault {
  // The first seven act on the estimate the controller sees (and the links,
  // the battery); LaserUnplugged and TrackerLost on the simulated sensors
  // (they need the fusion: with truth_plus_noise nothing reads those sensors).
  enum class Kind {
    position_lost, position_degraded, height_lost, autopilot_link_lost, base_link_lost, battery_drain, estimator_jump,
    laser_unplugged, tracker_lost,
    pilot_takeover,  // the safety pilot's serial switch off for `value` seconds; the operator resumes after
  };
  Kind kind = Kind::position_lost;
  double at_s = 0;  // after the start of the mission
  Eigen::Vector3d jump = Eigen::Vector3d::Zero();  // EstimatorJump: the estimate's jump [m]
  double value = 0;  // PositionDegraded: sigma [m]; BatteryDrain: new state of charge; PilotTakeover: [s]
};

enum class Estimator { truth_plus_noise, fusion };
const char* to_string(Estimator e);

struct SimFlightConfig {
  Estimator estimator = Estimator::truth_plus_noise;
  SimSensorsConfig sensors;       // fusion: the simulated sensors
  // fusion: the fusion's configuration; empty: fusion_config_for(sensors).
  std::optional<estimation::fusion::FusionConfig> fusion;
  double estimation_rate_hz = 100;  // fusion: the estimation loop's rate
  control::ExecutiveConfig executive;
  control::LowLevelCommanderConfig commander;
  double resume_delay_s = 1.0;  // PilotTakeover: the operator resumes this long after the switch is back
  hal::sim::SimVehicleConfig vehicle;
  // How the setpoint goes on the wire and how the simulated ARM7 reads it
  // back: the vehicle description's CTRL_INPUT scaling (default_config()).
  drivers::asctec::CommandScale command_scale;
  std::uint64_t seed = 1;
  double rate_hz = 200;
  double max_duration_s = 400;
  double start_x = 2, start_y = 2, start_yaw = 0;
  std::vector<Fault> faults;
  int record_every = 10;  // one sample every n control cycles
};

// The built-in vehicle description's command scaling, battery and failsafe
// voltages; the failsafe geofence set to the simulated hold.
SimFlightConfig default_config();

struct FlightSample {
  double t = 0;  // [s] since the mission's start
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  double roll = 0, pitch = 0, yaw = 0;  // truth
  double cmd_roll = 0, cmd_pitch = 0, cmd_thrust = 0;
  double battery_voltage = 0;
  control::FlightPhase phase = control::FlightPhase::idle;
  // The estimate's flags as the controller saw them, and (fusion) the
  // sources in use: bit i is estimation::fusion::Source i.
  bool position_valid = false, height_valid = false;
  double position_sigma = 0;
  std::uint8_t sources = 0;
};

// Bit of a source in FlightSample::sources.
inline constexpr std::uint8_t source_bit(estimation::fusion::Source s) {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(s));
}

struct FlightResult {
  hal::kit::Status start;  // an error: refused before take-off (nothing flew)
  control::FlightPhase final_phase = control::FlightPhase::idle;
  hal::TimeNs start_ns = 0;  // the mission's start on the virtual clock (events are stamped on it)
  double duration_s = 0;
  bool landed = false;      // truth: on the floor, motors off
  bool reached_end = false; // the executive disarmed (not the time limit)
  int wall_collisions = 0;
  int collisions = 0;
  double max_floor_impact = 0;
  std::vector<hal::sim::Collision> collision_list;
  control::FailsafeAction latched = control::FailsafeAction::none;
  std::uint32_t latched_reasons = 0;
  std::vector<control::MissionEvent> events;
  std::vector<FlightSample> samples;
  // Truth minus reference while flying between and at waypoints.
  double tracking_rms = 0, tracking_max = 0;
  // Per waypoint: worst truth distance from the waypoint while holding there (-1: never held).
  std::vector<double> waypoint_error_max;
  // Largest change of the roll/pitch command between two control cycles [rad].
  double max_attitude_command_step = 0;
  std::uint64_t control_cycles = 0;
  std::uint32_t captures = 0;
  control::LowLevelCommanderCounters commander;  // motor starts and stops as the ARM7 confirmed them

  Estimator estimator = Estimator::truth_plus_noise;
  // Estimate minus truth while airborne [m]: horizontal and vertical, rms and
  // max, each over only the time the estimate claimed that part valid; the
  // airborne time and the time each part was flagged invalid beside them [s].
  double estimate_error_xy_rms = 0, estimate_error_xy_max = 0;
  double estimate_error_z_rms = 0, estimate_error_z_max = 0;
  double airborne_s = 0, position_invalid_s = 0, height_invalid_s = 0;
  // Fusion only: each source's status at the end, the fraction of airborne
  // time it was in use, the estimation loop's cycles, and the sensors' counts.
  std::array<estimation::fusion::SourceStatus, estimation::fusion::kSourceCount> sources{};
  std::array<double, estimation::fusion::kSourceCount> source_active_fraction{};
  std::uint64_t estimation_cycles = 0;
  std::uint32_t estimator_resets = 0;
  std::uint64_t late_inputs = 0;
  SensorStats sensor_stats;
};

FlightResult fly(const control::Mission& mission, const SimFlightConfig& cfg);

}  // namespace firmware::sim
