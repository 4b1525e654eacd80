#pragma once
// The vehicle description: the one place for the facts of the airframe the
// software flies (where the scanner sits and which steps its mirrors take,
// the downward camera's calibration and mounting, the autopilot's link and
// command scaling, the battery). A YAML file (firmware/vehicles/pelican.yaml)
// read with yaml-cpp; every key is checked and an error names the file, the
// line and the key path ("pelican.yaml:30: scanner.mirror_a.first: 800 is
// outside 44..725"). The flight image, the simulator and the replay tools
// all build their configuration from it, through the functions below, so
// the simulated vehicle is the one the image is configured for.
//
// The file is also compiled into every program (builtin_vehicle()), so the
// static flight image needs nothing beside it; --vehicle FILE reads another.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <optional>

#include "control/mission/mission.hpp"
#include "control/mission/mission_executive.hpp"
#include "drivers/asctec/asctec_codec.hpp"
#include "drivers/asctec/asctec_link.hpp"
#include "drivers/urg/urg_driver.hpp"
#include "estimation/fusion/fusion_core.hpp"
#include "firmware/ground_link/link_parameters.hpp"
#include "hal/replay/dataset.hpp"
#include "hal/replay/result.hpp"

namespace firmware {

struct MirrorDescription {
  int first = 0, last = 0;  // device steps, inclusive
  double distance = 0.0;    // scanner centre to mirror, on the sector's centre beam [m]
  Eigen::Vector3d direction = Eigen::Vector3d(0, 0, -1);  // the deflected ray, body frame, unit
};

struct ScannerDescription {
  std::string port;
  std::uint32_t baud = 0;
  Eigen::Isometry3d T_BS = Eigen::Isometry3d::Identity();
  int first_step = 0, last_step = 0;  // requested
  double min_range = 0.0, max_range = 0.0;
  double rate_hz = 0.0;
  std::array<MirrorDescription, 2> mirror{};  // a, b
};

struct CameraDescription {
  std::string device;
  hal::replay::CameraCalibration calibration;  // model, rate, T_BS
};

struct AutopilotDescription {
  std::string port;
  std::uint32_t baud = 0;
  double poll_rate_hz = 0.0;
  drivers::asctec::CommandScale scale;
};

struct BatteryDescription {
  int cells = 0;
  double full_v = 0.0, empty_v = 0.0, low_v = 0.0, critical_v = 0.0;
  double capacity_ah = 0.0;
};

// How this vehicle flies its ground station's buttons (the mission executive's
// values, control::ExecutiveConfig): `flight` in the file.
struct FlightDescription {
  // Motors idling on the floor (armed_idle: an arm without a mission start)
  // are stopped after this long without a take-off [s], as PX4's COM_DISARM_PRFLT.
  double armed_idle_timeout_s = control::ExecutiveConfig{}.armed_idle_timeout_s;
  // A take-off without a height and without a loaded mission climbs to this [m].
  double default_takeoff_height = control::ExecutiveConfig{}.default_takeoff_height;
};

struct VehicleDescription {
  std::string name;
  // The hold's reference point (optional key `reference`): where W's origin
  // is on the Earth, W's x north. It places the vehicle on a ground
  // station's map (GPS_GLOBAL_ORIGIN, HOME_POSITION) and projects global
  // mission items (a .plan drawn on QGroundControl's map, an upload in
  // frames 0, 3, 10) on the hold. Absent: global items are refused.
  std::optional<control::GeoReference> reference;
  std::string source;  // the file it was read from
  ScannerDescription scanner;
  CameraDescription camera;
  AutopilotDescription autopilot;
  BatteryDescription battery;
  FlightDescription flight;
};

// The reference point, or null when the description has none.
inline const control::GeoReference* reference_of(const VehicleDescription& v) {
  return v.reference ? &*v.reference : nullptr;
}

// Reads and checks a description file.
hal::kit::Result<VehicleDescription> read_vehicle_description(const std::string& file);
// The same from text; `name` is what errors call the file.
hal::kit::Result<VehicleDescription> parse_vehicle_description(const std::string& text, const std::string& name);
// firmware/vehicles/pelican.yaml as it was when this program was built.
const VehicleDescription& builtin_vehicle();
// What is given to --vehicle's default: the built-in description's name.
inline constexpr const char* kBuiltinVehicleName = "firmware/vehicles/pelican.yaml (built in)";
// The resolved values, as YAML that read_vehicle_description accepts.
std::string vehicle_yaml(const VehicleDescription& v);

// The description's values as the ground link's read-only parameters
// (BAT_*, LAS_*, CAM_*, LL_*): what a ground station's parameter list shows.
std::vector<LinkParameter> vehicle_parameters(const VehicleDescription& v);

// --- what each part of the software is configured with ---------------------
// The URG driver: port, requested steps and mirror sectors.
drivers::urg::UrgDriverConfig urg_config(const VehicleDescription& v);
// The scanner as a calibration, beam i = device step first_step + i, for
// beams first_step..last_step (the image: the requested steps; the
// simulator and the rendered datasets: every step 0..768). Mirror origins
// follow from the mounting, the distance and the sector's centre beam.
hal::replay::LaserCalibration laser_calibration(const VehicleDescription& v, int first_step, int last_step);
// The mission executive's values that the description gives: the flight
// section's armed-idle timeout and default take-off height, and the
// battery's low and critical voltages for the failsafe. The rest of `c` stays.
void apply_vehicle(const VehicleDescription& v, control::ExecutiveConfig& c);
// The AscTec link: port, baud, poll rate, command scaling.
drivers::asctec::AsctecLinkConfig asctec_config(const VehicleDescription& v);

// The camera a replay runs with: the dataset's own calibration (its
// sensor.yaml, or sFly's intrinsics file) wins; a dataset camera without
// intrinsics gets the vehicle's.
hal::replay::CameraCalibration replay_camera(const hal::replay::CameraCalibration& dataset, const VehicleDescription& v);

// The fusion of the flight image for scans as the URG driver delivers them
// (beam 0 = the first requested step); the camera odometer is a source when
// `camera` is true.
estimation::fusion::FusionConfig flight_fusion_config(const VehicleDescription& v, bool camera = false);

// Sets the fusion's laser side from a scanner calibration (scan0/sensor.yaml,
// or the vehicle's): its mounting and range limits, the beams between the
// mirror sectors for matching, and the mirror sectors for heights.
void apply_laser_calibration(const hal::replay::LaserCalibration& l, estimation::fusion::FusionConfig& c);
// The beams between the mirror sectors (inclusive), the ones that see walls.
void horizontal_beams(const hal::replay::LaserCalibration& l, int& first, int& last);

}  // namespace firmware
