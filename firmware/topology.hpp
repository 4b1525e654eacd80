#pragma once
// The running system, built in one place from a clock and a set of devices:
// the rings and latest-value buffers, the drivers, the estimation loop with
// its camera odometer, the control loop with the mission, the estimator log.
// Each world's main (the flight image on the vehicle, the hardware-in-the-
// loop simulation) builds one Topology and chooses only the devices and the
// options; rates, priorities, ring sizes and the order of steps are here.
//
//   part              rate         SCHED_FIFO  what it does
//   control loop      200 Hz       80          flight: estimate -> mission executive -> motor
//                                              sequences -> CTRL_INPUT (firmware/flight_control.hpp)
//   estimation loop   100 Hz       70          fuse: drain the rings, EKF, publish, log
//                                              (estimation/loop)
//   laser worker      own thread   -           each scan -> laser odometry, mirror heights
//   asctec driver     own thread   -           polls the ARM7 at the vehicle description's rate
//   urg driver        own thread   -           scans at 10 Hz
//   camera            two threads  -           the uEye driver; frames -> ground-camera odometer
//   dronecan node     own thread   -           battery, rangefinder (when a CAN bus is given)
//   log writer        own thread   -           the estimator log's blocks to its file
//   capture worker    own thread   -           pose-tagged images into the catalog (--catalog DIR;
//                                              firmware/capture_link.hpp): the control loop's
//                                              requests, the estimation loop's poses and the
//                                              camera thread's next frame meet there
//
// On threads (start/stop: the vehicle, and the simulation's --realtime) every
// part runs on its own thread. In lockstep (add_to: the simulation) the same
// step functions run on one thread of virtual time, at each instant in the
// order: drivers, camera, laser worker, estimation loop, control loop (the
// log writer keeps its thread).
#include <atomic>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "drivers/asctec/asctec_link.hpp"
#include "drivers/dronecan/dronecan_node.hpp"
#include "drivers/ueye/ueye_camera.hpp"
#include "drivers/urg/urg_driver.hpp"
#include "estimation/loop/estimation_loop.hpp"
#include "firmware/capture_link.hpp"
#include "estimation/loop/ground_camera_worker.hpp"
#include "estimation/loop/laser_odometry_worker.hpp"
#include "estimation/loop/log_writer.hpp"
#include "firmware/flight_control.hpp"
#include "firmware/loop_thread.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/lockstep_schedule.hpp"
#include "hal/posix/video/v4l2_video_device.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/triple_buffer.hpp"

namespace firmware {

struct LoopSpec {
  const char* name;
  double rate_hz;
  int fifo_priority;
  const char* steps;  // what it runs, for --help and the status lines
};
inline constexpr LoopSpec kControlLoop{"control", 200.0, 80,
                                       "flight (estimate, mission executive, motor sequences, CTRL_INPUT)"};
inline constexpr LoopSpec kEstimationLoop{"estimation", 100.0, 70, "fuse (drain rings, EKF, publish, log)"};

// Every ring between the parts, by what flows through it. Sized for the
// longest a consumer may fall behind: the estimation loop drains every 10 ms,
// the camera worker every frame (50 ms), the control loop every 5 ms.
struct RingSizes {
  static constexpr std::size_t kAttitude = 256, kImu = 512, kBaro = 256;  // ARM7 at up to 100 Hz
  static constexpr std::size_t kFlightState = 32, kBattery = 32;          // ARM7's slow packets -> control
  static constexpr std::size_t kScans = 8;                                // 10 Hz, each ~6 kB
  static constexpr std::size_t kCameraIncrements = 32;                    // 20 Hz, from the camera thread
  static constexpr std::size_t kLaserIncrements = 16, kMirrorHeights = 16; // 10 Hz, from the laser worker
  static constexpr std::size_t kTracker = 64;                             // base station, 10 Hz
};

// The devices a world provides. The ARM7's and the scanner's ports are
// required; a camera needs the V4L2 seam (the kernel's system calls, or the
// emulator's) and a CAN bus the DroneCAN node.
// A path left empty is the vehicle description's.
struct Devices {
  hal::SerialPort* asctec = nullptr;
  std::string asctec_path;
  hal::SerialPort* urg = nullptr;
  std::string urg_path;
  hal::posix::VideoSyscalls* video = nullptr;
  std::string camera_path;
  hal::CanBus* can = nullptr;
  std::string can_interface;  // "": the DroneCAN node's default (can0)
};

struct TopologyOptions {
  VehicleDescription vehicle = builtin_vehicle();
  bool camera = false;   // the downward camera and its odometer (needs Devices::video)
  // The optical tracker's fixes fused (they come through tracker_in(): the
  // base station's link; the simulation's world). Off: no base station.
  bool tracker = false;
  // The whole fusion configuration, instead of the vehicle description's
  // with the camera and tracker switches above (the replay: a dataset's own).
  std::optional<estimation::fusion::FusionConfig> fusion;
  std::string log_path;  // the estimator log ("": none)
  // The image catalog the capture requests store into ("": none; needs the
  // camera), the mission name its rows carry, and whether to tag UTC.
  std::string catalog_dir;
  std::string mission_name;
  bool capture_wall_clock = true;
  std::uint64_t catalog_reserve_bytes = payload::catalog::CatalogOptions{}.reserve_bytes;  // free space a capture must leave
  bool realtime = false; // threads: SCHED_FIFO, mlockall, prefaulted stacks
  control::ExecutiveConfig executive;
  control::LowLevelCommanderConfig commander;
  // Where the vehicle stands when the image starts (the estimate's origin).
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();
  double start_yaw = 0;
  bool initialise_at_start = false;
};

class Topology {
 public:
  Topology(hal::Clock& clock, const Devices& devices, const TopologyOptions& options);
  ~Topology();
  Topology(const Topology&) = delete;
  Topology& operator=(const Topology&) = delete;

  // Empty, or why it cannot run (a log file that does not open).
  const std::string& error() const noexcept { return error_; }

  // The base station's side: optical-tracker fixes go in here (one producer).
  hal::SpscRing<estimation::fusion::TrackerInput>& tracker_in() noexcept { return tracker_; }

  // --- on threads ---
  void start();
  // Only the estimation and control loops and the log (no driver, no worker
  // thread): the image's --no-devices, to see the loops run on a bench.
  void start_loops_only();
  // Stops the loops, the drivers and the log in the safe order, joins every thread.
  void stop();
  // Every thread's entry catches an exception, names the thread and ends it
  // (hal/kit/thread_guard.hpp: hal::kit::thread_failures() counts them); the
  // control loop's own failure means nothing of ours can land the vehicle.
  bool control_loop_failed() const noexcept { return control_thread_ && control_thread_->failed(); }

  // --- lockstep ---
  // Adds the parts' steps to the schedule, in the order stated above. The
  // drivers and the camera are stepped every `device_period`.
  void add_to(hal::LockstepSchedule& schedule, hal::TimeNs device_period = hal::kNsPerMs);

  FlightControl& flight() noexcept { return *flight_; }
  // The drivers' own status (thread-safe snapshots).
  const drivers::urg::UrgDriver& urg() const noexcept { return *urg_; }
  const drivers::asctec::AsctecLink& asctec() const noexcept { return *asctec_; }
  estimation::loop::EstimationLoop& estimation() noexcept { return *estimation_; }
  // The fusion's output with its health report (one reader: the main thread).
  const estimation::fusion::FusedEstimate& telemetry() noexcept { return telemetry_.read(); }
  const estimation::loop::GroundCameraWorker* camera_worker() const noexcept { return camera_worker_.get(); }
  const estimation::loop::LaserOdometryWorker& laser_worker() const noexcept { return *laser_worker_; }
  // The capture path (nullptr without a catalog or a camera); its counters
  // and status line are thread-safe.
  CaptureLink* capture() noexcept { return capture_.get(); }
  // Writes the captures still queued and stops the capture worker (lockstep:
  // before reading the catalog; stop() does it on threads).
  void stop_capture();
  // The devices, in a fixed order: asctec, urg, then camera and dronecan
  // when present; their driver's name, the path it opens, its snapshot.
  std::size_t device_count() const noexcept { return device_names_.size(); }
  const char* device_name(std::size_t i) const noexcept { return device_names_[i]; }
  const std::string& device_path(std::size_t i) const noexcept { return device_paths_[i]; }
  drivers::DriverStatus device_status(std::size_t i) const noexcept;

  // Every driver's status, one line each, then the loops' timing (threads only).
  void print_status(std::FILE* out);

 private:
  // One frame from the driver through the odometer, if one is there; false
  // when none went through (none came, or it waits for its attitude).
  bool camera_step();
  // The loops' bodies: the fusion or the flight, then the capture path's side of it.
  void fuse_step(const hal::Tick& t);
  void flight_step(const hal::Tick& t);
  void start_loops();
  void start_log();
  void stop_log();

  hal::Clock& clock_;
  TopologyOptions options_;
  std::string error_;

  // Rings and buffers.
  hal::SpscRing<msg::AttitudeSample> attitude_{RingSizes::kAttitude};
  hal::SpscRing<msg::ImuSample> imu_{RingSizes::kImu};
  hal::SpscRing<msg::HeightSample> baro_{RingSizes::kBaro};
  hal::SpscRing<msg::FlightStateSample> flight_state_{RingSizes::kFlightState};
  hal::SpscRing<msg::BatteryVoltageSample> battery_{RingSizes::kBattery};
  hal::SpscRing<msg::LaserScan> scans_{RingSizes::kScans};
  hal::SpscRing<estimation::fusion::OdometryInput> camera_increments_{RingSizes::kCameraIncrements};
  hal::SpscRing<estimation::fusion::OdometryInput> laser_increments_{RingSizes::kLaserIncrements};
  hal::SpscRing<estimation::fusion::HeightInput> mirror_heights_{RingSizes::kMirrorHeights};
  hal::SpscRing<estimation::fusion::TrackerInput> tracker_{RingSizes::kTracker};
  hal::TripleBuffer<msg::VehicleEstimate> to_control_{msg::VehicleEstimate{}};
  hal::TripleBuffer<estimation::fusion::FusedEstimate> telemetry_{estimation::fusion::FusedEstimate{}};

  // Parts (in construction order; destroyed the other way round).
  std::unique_ptr<estimation::loop::LogWriter> log_;
  std::unique_ptr<estimation::loop::GroundCameraWorker> camera_worker_;
  std::unique_ptr<estimation::loop::LaserOdometryWorker> laser_worker_;
  std::unique_ptr<estimation::loop::EstimationLoop> estimation_;
  std::unique_ptr<drivers::asctec::AsctecLink> asctec_;
  std::unique_ptr<drivers::urg::UrgDriver> urg_;
  std::unique_ptr<hal::posix::V4l2VideoDevice> video_;
  std::unique_ptr<drivers::ueye::UeyeCamera> camera_;
  std::unique_ptr<drivers::dronecan::DronecanNode> can_node_;
  std::unique_ptr<FlightControl> flight_;
  std::unique_ptr<CaptureLink> capture_;
  std::optional<drivers::ueye::FrameHandle> pending_frame_;  // waiting for its attitude (or its pose, to capture)
  bool pending_frame_odometry_done_ = false;
  std::vector<const char*> device_names_;
  std::vector<std::string> device_paths_;

  // Threads.
  std::unique_ptr<LoopThread> estimation_thread_, control_thread_;
  std::atomic<bool> camera_stop_{false};
  std::thread camera_thread_;
  std::atomic<bool> laser_stop_{false};
  std::thread laser_thread_;
  bool started_ = false;
  bool devices_started_ = false;
  bool log_started_ = false;
};

}  // namespace firmware
