#pragma once
// A flight in hardware-in-the-loop simulation: the flight image's topology
// (firmware/topology.hpp: the real drivers, the estimation loop with the
// camera odometer, the control loop with the mission) on the simulated
// world's devices (hal/sim/world: the URG, AscTec, V4L2 camera and DroneCAN
// behind their wire protocols, the optical tracker's fixes), all on one
// lockstep schedule of virtual time. Deterministic for a seed.
//
// Order at each instant: the world (the vehicle advances, the emulators
// answer), the tracker's arrived fixes into the estimation loop's ring, then
// the topology's parts in its stated order, then the operator and recorder.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/mission/mission.hpp"
#include "control/mission/mission_executive.hpp"
#include "firmware/vehicle_description.hpp"
#include "control/position/low_level_commander.hpp"
#include "hal/sim/world/sim_world.hpp"

namespace firmware::sim {

struct HilConfig {
  std::uint64_t seed = 1;
  bool wind = false;
  bool camera = true;  // the ground camera rendered and its odometer in the loop
  double start_x = 2.0, start_y = 2.0, start_yaw = 0.0;
  double warm_up_s = 3.0;        // on the floor before the start request (every source fused)
  double max_duration_s = 300;   // after the start request
  std::vector<hal::sim::world::WorldFault> faults;
  VehicleDescription vehicle = builtin_vehicle();
};

struct HilSample {
  double t = 0;  // [s] since the start request
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  control::FlightPhase phase = control::FlightPhase::Idle;
  bool position_valid = false;
};

struct HilResult {
  std::string start_error;  // non-empty: the start request was refused (nothing flew)
  control::FlightPhase final_phase = control::FlightPhase::Idle;
  bool landed = false;       // truth: on the floor, motors off
  bool reached_end = false;  // the executive disarmed before the time limit
  int wall_collisions = 0;
  double max_height = 0;     // truth [m]
  int waypoints_reached = 0;
  std::uint32_t captures = 0;
  double duration_s = 0;
  double estimate_error_xy_rms = 0;  // while airborne and claimed valid [m]
  std::vector<control::MissionEvent> events;
  std::vector<HilSample> samples;  // 10 Hz
  control::LowLevelCommanderCounters commander;
  std::uint64_t scans_fused = 0, frames_processed = 0;
};

// The world's configuration for the vehicle a description gives: the
// scanner, camera and autopilot scaling the image is configured with.
hal::sim::world::SimWorldConfig world_config_for(const HilConfig& cfg);

HilResult fly_hil(const control::Mission& mission, const HilConfig& cfg);

}  // namespace firmware::sim
