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
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/mission/mission.hpp"
#include "firmware/capture_link.hpp"
#include "control/mission/mission_executive.hpp"
#include "firmware/vehicle_description.hpp"
#include "control/position/low_level_commander.hpp"
#include "estimation/fusion/fusion_core.hpp"
#include "estimation/fusion/fusion_types.hpp"
#include "hal/lockstep_schedule.hpp"
#include "hal/sim/world/sim_world.hpp"

namespace firmware::sim {

// Once a simulated second, for a progress line (the caller's thread, in the
// schedule: keep it short).
struct HilProgress {
  double t = 0;        // [s] since the start request (negative: warming up)
  double wall_s = 0;   // [s] of wall time since the schedule began
  double sim_s = 0;    // [s] of simulated time since the schedule began
  control::FlightPhase phase = control::FlightPhase::idle;
  int waypoint = -1;   // the executive's current waypoint (-1: none yet)
  int waypoints = 0;   // in the mission
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
};

struct HilConfig {
  std::uint64_t seed = 1;
  bool wind = false;
  bool camera = true;  // the ground camera rendered and its odometer in the loop
  double start_x = 2.0, start_y = 2.0, start_yaw = 0.0;
  double warm_up_s = 3.0;        // on the floor before the start request (every source fused)
  double max_duration_s = 300;   // after the start request
  std::vector<hal::sim::world::WorldFault> faults;  // at_s since the world's start (the start request is at warm_up_s)
  VehicleDescription vehicle = builtin_vehicle();
  std::function<void(const HilProgress&)> progress;  // empty: none
  // The base station in the loop, as the image's --gcs has it: a ground
  // station on the schedule sends GCS heartbeats at 1 Hz over an in-process
  // datagram pair to a GroundLink, whose last heartbeat is the failsafe's
  // base-link input. It goes quiet ground_link_cut_s after the start
  // request (< 0: never): the link is cut.
  bool ground_link = false;
  double ground_link_cut_s = -1;
  // With ground_link: the ground station flies the vehicle as QGroundControl's
  // buttons do, every command signed with a key both ends share, instead of
  // the operator's start request: arm at the start, take-off (param7 NaN: the
  // mission's height) once armed idle, mission start after ground_hold_s in
  // the take-off hold; the mission lands by itself. Its COMMAND_ACKs and the
  // landed states it saw are in HilResult.
  bool ground_commands = false;
  double ground_hold_s = 2.0;
  // The image catalog the capture requests store the rendered frames into
  // ("": none; needs the camera), and the mission name its rows carry.
  std::string catalog_dir;
  std::string mission_name = "hil";
  std::uint64_t catalog_reserve_bytes = payload::catalog::CatalogOptions{}.reserve_bytes;  // tests: a "full" disk
  // Told around every lockstep step (tests: allocations per task); nullptr: none.
  hal::LockstepSchedule::Observer* observer = nullptr;
  // Changes the fusion's configuration before the flight (the vehicle
  // description's, with the camera as above and the tracker on): a variant
  // measured against the defaults (hil_tables --publish-through-camera,
  // --camera-noise). Empty: the defaults.
  std::function<void(estimation::fusion::FusionConfig&)> configure_fusion;
};

// Bit of a fusion source in HilSample::sources_enabled / sources_active.
inline constexpr std::uint8_t hil_source_bit(estimation::fusion::Source s) {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(s));
}

struct HilSample {
  double t = 0;  // [s] since the start request
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();   // what the control loop flew on
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();  // the executive's setpoint position
  double truth_yaw = 0, estimate_yaw = 0, reference_yaw = 0;  // [rad]
  control::FlightPhase phase = control::FlightPhase::idle;
  int waypoint = -1;
  bool position_valid = false;
  bool height_valid = false;     // the fusion's
  double position_sigma = 0;     // the fusion's 1 sigma horizontal [m]
  bool on_ground = true;         // truth
  double battery_voltage = 0;    // truth, loaded [V]
  double battery_charge = 0;     // truth, state of charge 0..1
  // The fusion's sources: enabled, in use (bits: hil_source_bit), and why each is out.
  std::uint8_t sources_enabled = 0, sources_active = 0;
  std::array<estimation::fusion::OutReason, estimation::fusion::kSourceCount> out_reason{};
};

// A capture request with the pose the images are tagged with (the estimate's)
// and where the vehicle truly was when the request was reported.
struct HilCapture {
  double t = 0;  // [s] since the start request
  int waypoint = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // tagged (estimate)
  double roll = 0, pitch = 0, yaw = 0;                 // tagged [rad]
  Eigen::Vector3d error = Eigen::Vector3d::Zero();     // tagged position minus the waypoint
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();     // truth at the report (up to 0.1 s later)
};

// The truth at 100 Hz (with a catalog: to judge each image's pose).
struct HilTruthSample {
  hal::TimeNs t = 0;  // on the virtual clock, as the captures' t
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0, pitch = 0, yaw = 0;
};

// One lockstep step's wall time per run.
struct StepTiming {
  std::string name;
  std::uint64_t runs = 0;
  double mean_us = 0, p50_us = 0, p99_us = 0, max_us = 0;
};

struct HilResult {
  std::string start_error;  // non-empty: the start request was refused (nothing flew)
  control::FlightPhase final_phase = control::FlightPhase::idle;
  bool landed = false;       // truth: on the floor, motors off
  bool reached_end = false;  // the executive disarmed before the time limit
  int wall_collisions = 0;
  double max_height = 0;     // truth [m]
  int waypoints_reached = 0;
  std::uint32_t captures = 0;
  double duration_s = 0;
  double estimate_error_xy_rms = 0;  // while airborne and claimed valid [m]
  double valid_airborne_s = 0, invalid_airborne_s = 0;  // time airborne with the estimate claimed valid / not
  hal::TimeNs start_ns = 0;  // the start request on the virtual clock (events are stamped on it)
  std::vector<control::MissionEvent> events;
  std::vector<HilSample> samples;  // 10 Hz
  std::vector<HilCapture> capture_list;
  // The first failsafe decision (None: none) and when [s since the start].
  control::FailsafeAction first_failsafe = control::FailsafeAction::none;
  std::uint32_t first_failsafe_reasons = 0;
  double first_failsafe_t = -1;
  control::FailsafeAction latched = control::FailsafeAction::none;  // at the end
  std::vector<hal::sim::Collision> collisions;  // walls, ceiling and hard floor contact
  int floor_collisions = 0;                     // floor contact faster than the vehicle's hard-landing speed
  double max_floor_impact = 0;                  // [m/s]
  std::vector<StepTiming> timing;               // each lockstep step, in the schedule's order
  double wall_s = 0;                            // wall time of the whole schedule
  double realtime_factor = 0;                   // simulated / wall time
  control::LowLevelCommanderCounters commander;
  std::uint64_t scans_fused = 0, frames_processed = 0;
  // With ground_link: what the vehicle's end counted.
  std::uint64_t gcs_heartbeats = 0, link_losses = 0;
  std::uint64_t captures_reported = 0;  // CAMERA_IMAGE_CAPTURED sent (with a catalog)
  // With ground_commands: each COMMAND_ACK the ground station got (command,
  // result), each change of EXTENDED_SYS_STATE's landed state, and the
  // phases the flight went through (each change).
  struct Ack {
    std::uint16_t command = 0;
    std::uint8_t result = 0;
  };
  std::vector<Ack> gcs_acks;
  std::vector<std::uint8_t> landed_states;
  std::vector<control::FlightPhase> phases;
  // With a catalog: the capture path's counters once its worker wrote
  // everything, and the truth track.
  bool catalog = false;
  CaptureLinkCounters capture;
  std::string capture_status;  // its status line at the end (the last error too)
  std::string catalog_error;  // the catalog could not be opened (nothing flew)
  std::vector<HilTruthSample> truth_track;
};

// The truth at t (virtual clock), interpolated in the 100 Hz track; false
// outside it.
bool truth_at(const HilResult& r, hal::TimeNs t, HilTruthSample& out);

// The world's configuration for the vehicle a description gives: the
// scanner, camera and autopilot scaling the image is configured with.
hal::sim::world::SimWorldConfig world_config_for(const HilConfig& cfg);

HilResult fly_hil(const control::Mission& mission, const HilConfig& cfg);

}  // namespace firmware::sim
