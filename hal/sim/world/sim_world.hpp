#pragma once
// The simulated world for hardware in the loop through the real drivers: the
// Pelican in its cargo hold, every device behind its wire protocol, stepped
// in lockstep on a virtual clock in the drivers' own process.
//
//   URG-04LX: a SerialLink (12 Mbit/s USB, paced) and the UrgEmulator, whose
//     scans are hal/sim/laser's LaserScanner ray-cast in the CargoHold at the
//     vehicle's true pose when the scan is sent (mirror sectors included).
//   AscTec LL: a SerialLink at 57600 baud (the autopilot_corrupt fault is
//     the emulator's corrupt_fraction: each frame's CRC broken with that
//     probability) and the AsctecEmulator. Its reports
//     are the truth through hal/sim/vehicle/autopilot_sensors (attitude with
//     the wandering roll/pitch error, IMU specific force with noise and bias,
//     pressure height), LL_STATUS's battery and motors are the vehicle's, RC
//     channel 5 is the pilot's serial switch. Every CTRL_INPUT it accepts
//     (checksum good, switch on) goes to SimulatedVehicle::command at the
//     time it was read, whose ARM7 starts the motors by the sticks; an
//     emergency stop (">*>me") stops the vehicle's motors in that step.
//   Ground camera: the V4l2CameraEmulator behind hal::posix::VideoSyscalls;
//     each frame is FastFloorRenderer's view from the vehicle's true pose at
//     the world's last step (the capture happens in the driver's ioctl or
//     poll, after the world stepped to the same clock) through the camera's
//     mounting; exposure and gain scale the radiance.
//   DroneCAN: a VirtualCanBus with a battery monitor (the vehicle's battery
//     model) and a rangefinder (the truth's height along the tilted body z).
//   Optical tracker: OpticalTracker's fixes (latency, losses, occlusions) as
//     plain data, collected by pop_tracker_fix() once they have arrived.
//
// step(now), in this order:
//   1. the faults that begin or end by now;
//   2. the vehicle advanced to now, stopping at each tracker tick on the way
//      to sample it (the vehicle integrates in its own sub-steps);
//   3. the URG emulator, then the AscTec emulator (it reads what the drivers
//      wrote, answers polls from the truth at now, hands commands on), then
//      the DroneCAN devices (the clock's now);
//   4. tracker fixes whose arrival is due move to the delivered queue.
// The caller then steps its drivers with step(0) at the same clock. The
// camera needs no step: its emulator captures lazily on the driver's calls.
//
// Deterministic: one seed, each model its own generator stream, nothing read
// from real time; the same seed and config give the same bytes on every link.
//
// Not flight code: step() allocates (the scanner's ray-cast returns one
// vector per scan, the emulators build each reply in a std::string, the
// std::function sources); the camera frames are rendered into the
// emulator's buffers without allocation. See hal/README.md.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "hal/sim/camera/fast_floor_renderer.hpp"
#include "hal/sim/camera/floor_renderer.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"
#include "hal/sim/emulators/camera/v4l2_camera_emulator.hpp"
#include "hal/sim/emulators/dronecan/dronecan_device_emulator.hpp"
#include "hal/sim/emulators/dronecan/virtual_can_bus.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"
#include "hal/sim/laser/cargo_hold.hpp"
#include "hal/sim/laser/laser_scanner.hpp"
#include "hal/sim/laser/sensor_streams.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/sim/vehicle/autopilot_sensors.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"
#include "hal/virtual_clock.hpp"

namespace hal::sim::world {

// The failures of issue 11's table, by time.
enum class FaultKind : std::uint8_t {
  camera_black,        // the lens covered: every frame black
  floor_textureless,   // the floor without texture: a flat grey of `value` (default 128)
  laser_unplugged,     // the URG's cable out (its link unplugged), back in after the duration
  tracker_lost,        // the tracker loses the vehicle: no fixes
  autopilot_corrupt,   // the AscTec link corrupts a fraction `value` (default 0.1) of its replies' CRCs
  battery_low,         // the battery's charge drops to `value` (default 0.1) at at_s
  serial_switch_off,   // the pilot's channel-5 switch off: the ARM7 ignores serial commands
  autopilot_unplugged, // the AscTec serial cable out (both ways), back in after the duration
  // (the last kind: programs that list the kinds iterate up to it)
};
const char* to_string(FaultKind k) noexcept;

struct WorldFault {
  FaultKind kind = FaultKind::laser_unplugged;
  double at_s = 0.0;        // since the world's start
  double duration_s = 0.0;  // <= 0: for the rest of the run
  double value = -1.0;      // < 0: the kind's default
};

struct ScannerSetup {
  laser::ScannerModel model;  // required: the vehicle description's (firmware/sim/sim_description.hpp)
  std::string path = "/dev/ttyACM0";
  std::uint32_t baud = 12'000'000;  // the URG's USB CDC-ACM (full speed)
};

struct CameraSetup {
  // Required: the vehicle description's camera (firmware/sim/sim_description.hpp).
  camera::PinholeRadtan intrinsics;
  Eigen::Isometry3d T_BC = Eigen::Isometry3d::Identity();  // camera in body (OpenCV camera frame)
  std::string path = "/dev/video0";
  std::uint64_t texture_seed = 5;
  int texture_size = 512;
  double metres_per_texel = 0.0025;
  double noise_sigma = 2.0;            // grey levels
  double vignetting = 0.25;
  double reference_exposure_ms = 5.0;  // exposure at which the floor's radiance is as textured
};

// How the ARM7 reads an accepted CTRL_INPUT: the AscTec codec's decoding with
// the vehicle description's scaling (firmware/sim/sim_description.hpp gives
// it; hal/sim knows neither the codec nor the description).
using Arm7Reads = std::function<AttitudeTargets(const AsctecReceivedCommand&)>;

struct AutopilotSetup {
  AutopilotSensorParams sensors;
  laser::BaroSpec baro;
  std::string path = "/dev/ttyS0";
  std::uint32_t baud = 57600;
  Arm7Reads reads;  // required
};

struct CanSetup {
  std::string interface_name = "can0";
  std::uint8_t battery_node = 10, rangefinder_node = 11;
  double rangefinder_max_m = 8.0, rangefinder_min_m = 0.05;
};

// The wind of a hold with its hatches open, as fly_sim --wind has it: 1 m/s
// along x, 0.5 m/s turbulence, gusts of 2.5 m/s across y at 20 s (4 s) and
// against x at 45 s (3 s) after the world's start.
DisturbanceParams standard_hold_wind();

struct SimWorldConfig {
  std::uint64_t seed = 1;
  SimVehicleConfig vehicle;    // its hold box is the hold's walls, floor and ceiling
  // false: the vehicle config's wind, turbulence and gusts are zeroed; true:
  // the vehicle config's, or standard_hold_wind() when it has none.
  bool wind = false;
  double start_x = 10.0, start_y = 7.5, start_yaw = 0.0;  // on the floor, motors off
  // The structure inside the box (frames, pillars, clutter; plates go under `path`).
  laser::HoldSpec hold;
  std::vector<Eigen::Vector3d> path;
  ScannerSetup scanner;
  AutopilotSetup autopilot;
  CameraSetup camera;
  CanSetup can;
  laser::TrackerSpec tracker;
  std::vector<WorldFault> faults;
};

struct WorldCounters {
  std::uint64_t steps = 0;
  std::uint64_t scans = 0;            // scans ray-cast for the URG emulator
  std::uint64_t frames_rendered = 0;
  std::uint64_t commands = 0;         // CTRL_INPUTs handed to the vehicle
  std::uint64_t tracker_fixes = 0;    // delivered
  std::uint64_t tracker_fixes_dropped = 0;  // the delivered queue was full (nobody popping)
};

class SimWorld {
 public:
  static constexpr std::size_t kTrackerQueue = 64;

  // Allocates everything; the vehicle sits on the floor at the start pose.
  SimWorld(const SimWorldConfig& config, VirtualClock& clock);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // Advances the clock to now (if behind) and the world with it (the order
  // is in the file comment). now is non-decreasing.
  void step(TimeNs now);

  // What the topology opens.
  SerialPort& urg_port() noexcept { return urg_link_.host(); }
  const std::string& urg_path() const noexcept { return urg_link_.path(); }
  SerialPort& asctec_port() noexcept { return asctec_link_.host(); }
  const std::string& asctec_path() const noexcept { return asctec_link_.path(); }
  std::uint32_t asctec_baud() const noexcept { return cfg_.autopilot.baud; }
  posix::VideoSyscalls& camera_syscalls() noexcept { return *camera_; }
  const std::string& camera_path() const noexcept { return cfg_.camera.path; }
  // A new endpoint on the bus (one per driver that opens it).
  std::unique_ptr<VirtualCanBus::Endpoint> can_endpoint() { return can_bus_->endpoint(); }
  const std::string& can_interface() const noexcept { return cfg_.can.interface_name; }
  // The oldest tracker fix that has arrived, if any.
  bool pop_tracker_fix(TrackerFix& out) noexcept;

  // The truth and the parts, for tests and the report.
  SimulatedVehicle& vehicle() noexcept { return vehicle_; }
  const laser::CargoHold& hold() const noexcept { return hold_; }
  const laser::LaserScanner& scanner() const noexcept { return scanner_; }
  const camera::PinholeRadtan& camera_intrinsics() const noexcept { return intrinsics_; }
  const Eigen::Isometry3d& T_BC() const noexcept { return T_BC_; }
  Eigen::Isometry3d body_pose() const;  // T_WB from the truth now
  UrgEmulator& urg() noexcept { return *urg_; }
  AsctecEmulator& asctec() noexcept { return *asctec_; }
  emulators::camera::V4l2CameraEmulator& camera() noexcept { return *camera_; }
  const OpticalTracker& tracker() const noexcept { return tracker_; }
  const WorldCounters& counters() const noexcept { return counters_; }
  bool fault_active(FaultKind k) const noexcept { return active_[static_cast<std::size_t>(k)]; }
  bool serial_switch_on() const noexcept { return !fault_active(FaultKind::serial_switch_off); }

 private:
  static constexpr std::size_t kKinds = 8;
  void apply_faults(TimeNs now);
  void begin(const WorldFault& f, TimeNs now);
  void end(const WorldFault& f, TimeNs now);
  void advance_vehicle(TimeNs now);
  void fill_scan(std::uint64_t index, std::uint16_t* values, std::size_t steps);
  AsctecVehicleState autopilot_state(TimeNs now);
  void render(const emulators::camera::CaptureSettings& s, std::span<std::uint8_t> image);

  SimWorldConfig cfg_;
  VirtualClock& clock_;
  TimeNs start_;
  SimulatedVehicle vehicle_;
  laser::CargoHold hold_;
  laser::LaserScanner scanner_;
  std::uint64_t scan_seed_;
  AutopilotSensors autopilot_;
  PressureHeight baro_;
  OpticalTracker tracker_;
  TimeNs last_autopilot_t_ = -1;
  TimeNs tracker_period_, next_tracker_;

  camera::PinholeRadtan intrinsics_;
  Eigen::Isometry3d T_BC_;
  std::unique_ptr<camera::FastFloorRenderer> renderer_, flat_renderer_;

  SerialLink urg_link_;
  SerialLink asctec_link_;
  std::unique_ptr<UrgEmulator> urg_;
  std::unique_ptr<AsctecEmulator> asctec_;
  std::unique_ptr<emulators::camera::V4l2CameraEmulator> camera_;
  std::unique_ptr<VirtualCanBus> can_bus_;
  std::unique_ptr<VirtualCanBus::Endpoint> battery_ep_, rangefinder_ep_;
  std::unique_ptr<emulators::dronecan::BatteryEmulator> battery_;
  std::unique_ptr<emulators::dronecan::RangefinderEmulator> rangefinder_;

  // Faults: begun / ended per entry of cfg_.faults.
  std::vector<std::uint8_t> fault_phase_;  // 0 pending, 1 active, 2 over
  std::array<bool, kKinds> active_{};
  std::array<double, kKinds> value_{};
  std::uint64_t estops_seen_ = 0;

  // Tracker fixes: in flight (by arrival) and delivered.
  std::array<TrackerFix, kTrackerQueue> in_flight_{}, delivered_{};
  std::size_t in_flight_head_ = 0, in_flight_count_ = 0, delivered_head_ = 0, delivered_count_ = 0;

  WorldCounters counters_;
};

}  // namespace hal::sim::world
