// The flight image's main: wires the components onto the vehicle's HAL
// (hal/posix), starts their loops, and runs until SIGINT or SIGTERM.
//
// What runs here today (the topology below is what --help prints):
//   driver asctec (its own thread): attitude, IMU, pressure height -> rings
//   driver urg    (its own thread): laser scans -> ring
//   driver ueye + camera odometer (camera thread, with --camera-calibration):
//     frames matched with the attitude the loop forwards -> increments -> ring
//   estimation loop, 100 Hz, SCHED_FIFO 70: drain the rings, fuse (laser
//     odometry, mirror heights, EKF), publish the estimate, log every input
//   control loop,    200 Hz, SCHED_FIFO 80: reads the estimate (the mission
//     executive and position controller are wired in simulation only so far)
// Each loop reports its timing; the status line also gives the fusion's health.
#include <pthread.h>
#include <signal.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <string>
#include <string_view>
#include <vector>

#include "hal/msg/estimate.hpp"
#include "drivers/asctec/asctec_link.hpp"
#include "drivers/driver_status.hpp"
#include "drivers/urg/urg_driver.hpp"
#include "drivers/ueye/ueye_camera.hpp"
#include "estimation/loop/estimation_loop.hpp"
#include "estimation/loop/ground_camera_worker.hpp"
#include "estimation/loop/laser_odometry_worker.hpp"
#include "hal/posix/video/v4l2_video_device.hpp"
#include "hal/replay/euroc.hpp"
#include "estimation/loop/log_writer.hpp"
#include "firmware/build_info.hpp"
#include "firmware/loop_thread.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"

namespace {

struct LoopSpec {
  const char* name;
  double rate_hz;
  int fifo_priority;
  const char* steps;  // what the loop runs, for --help
};

constexpr LoopSpec kLoops[] = {
    {"estimation", 100.0, 70, "fuse (drain rings, laser odometry, mirror heights, EKF, log), publish-status"},
    {"control", 200.0, 80, "read-estimate, publish-status"},
};

// Every device path, rate and calibration not given here comes from the vehicle description.
struct Options {
  bool realtime = true;
  std::string vehicle;                 // the vehicle description ("": the built-in one)
  bool print_config = false;
  std::string asctec;                  // the AscTec LL processor's serial port ("": the description's)
  std::string urg;                     // the Hokuyo URG-04LX ("": the description's)
  std::string log;                     // the estimator log ("": none)
  std::string camera;                  // the downward uEye (V4L2) ("": the description's)
  std::string camera_calibration;      // "": no camera odometer; "vehicle": the description's; else a cam0/sensor.yaml
  bool devices = true;
  double run_for_s = 0;        // 0: until a signal
  double status_period_s = 10; // 0: no periodic status
};

void print_version() {
  std::printf("inspection-mav %s (%s), target %s, %s build\n", firmware::kVersion, firmware::kGitRevision,
              firmware::kBuildTarget, firmware::kBuildType);
}

void print_help() {
  print_version();
  std::printf(
      "\nOnboard flight software of the vessel-inspection MAV.\n\n"
      "usage: inspection-mav [--version] [--help] [--vehicle FILE] [--print-config] [--no-realtime]\n"
      "                      [--run-for SECONDS] [--status-period SECONDS] [--asctec TTY] [--urg TTY]\n"
      "                      [--log FILE] [--camera DEV --camera-calibration vehicle|SENSOR.yaml]\n"
      "                      [--no-devices]\n\n"
      "  --vehicle FILE         the vehicle description (mountings, scanner steps and mirrors,\n"
      "                         camera, autopilot scaling, battery); default: the one built in\n"
      "                         from firmware/vehicles/pelican.yaml\n"
      "  --print-config         print the vehicle description as resolved (YAML) and exit\n"
      "  --no-realtime          do not ask for SCHED_FIFO, mlockall or a pinned CPU\n"
      "  --asctec TTY           the autopilot's serial port (default: the description's)\n"
      "  --urg TTY              the laser scanner (default: the description's)\n"
      "  --log FILE             write the estimator log (every input of the fusion) to FILE\n"
      "  --camera DEV           the downward camera (default: the description's)\n"
      "  --camera-calibration C run the camera odometer with the description's calibration\n"
      "                         ('vehicle') or a EuRoC cam0/sensor.yaml; without it it is off\n"
      "  --no-devices           run the loops without starting the drivers\n"
      "  --run-for SECONDS      stop by itself after this long (default: until SIGINT/SIGTERM)\n"
      "  --status-period S      print each loop's timing every S seconds (0: never; default 10)\n\n"
      "components wired in this image:\n"
      "  hal        posix: CLOCK_MONOTONIC, absolute-deadline sleeps, termios serial ports\n"
      "  driver     asctec: LL processor link (attitude, IMU, pressure height)\n"
      "  driver     urg: Hokuyo URG-04LX, SCIP 2.0, the steps and mirror sectors of the vehicle description\n"
      "  driver     ueye: downward camera over V4L2 (with --camera-calibration)\n"
      "  estimation camera odometer on the camera thread; fusion: laser odometer, mirror heights,\n"
      "             baro, camera increments, EKF with per-source health (tracker: not wired yet)\n");
  for (const LoopSpec& l : kLoops) {
    std::printf("  loop       %-10s %6.1f Hz  SCHED_FIFO %d  steps: %s\n", l.name, l.rate_hz, l.fifo_priority,
                l.steps);
  }
}

bool parse_seconds(const char* text, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || v < 0) return false;
  out = v;
  return true;
}

// Returns 0 to go on, or the exit status to stop with (after printing).
int parse_args(int argc, char** argv, Options& opt) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--version") {
      print_version();
      return -1;
    }
    if (a == "--help" || a == "-h") {
      print_help();
      return -1;
    }
    if (a == "--no-realtime") {
      opt.realtime = false;
    } else if (a == "--print-config") {
      opt.print_config = true;
    } else if (a == "--no-devices") {
      opt.devices = false;
    } else if ((a == "--asctec" || a == "--urg" || a == "--log" || a == "--camera" || a == "--camera-calibration" ||
                a == "--vehicle") &&
               i + 1 < argc) {
      std::string& target = a == "--asctec"   ? opt.asctec
                            : a == "--urg"    ? opt.urg
                            : a == "--log"    ? opt.log
                            : a == "--camera" ? opt.camera
                            : a == "--vehicle" ? opt.vehicle
                                              : opt.camera_calibration;
      target = argv[++i];
    } else if ((a == "--run-for" || a == "--status-period") && i + 1 < argc) {
      double& target = (a == "--run-for") ? opt.run_for_s : opt.status_period_s;
      if (!parse_seconds(argv[++i], target)) {
        std::fprintf(stderr, "inspection-mav: %s needs a number of seconds >= 0, got '%s'\n", argv[i - 1], argv[i]);
        return 2;
      }
    } else {
      std::fprintf(stderr, "inspection-mav: unknown or incomplete option '%s' (see --help)\n", argv[i]);
      return 2;
    }
  }
  return 0;
}

void print_health(const estimation::fusion::FusedEstimate& e) {
  namespace ef = estimation::fusion;
  std::string line;
  for (int i = 0; i < ef::kSourceCount; ++i) {
    const ef::SourceStatus& s = e.sources[static_cast<std::size_t>(i)];
    if (!s.enabled) continue;
    char b[128];
    std::snprintf(b, sizeof b, " %s %s (%llu used)", ef::to_string(static_cast<ef::Source>(i)),
                  s.active ? "in" : ef::to_string(s.reason), static_cast<unsigned long long>(s.used));
    line += b;
  }
  std::fprintf(stderr, "inspection-mav: fusion position %s height %s;%s\n", e.position_valid ? "valid" : "invalid",
               e.height_valid ? "valid" : "invalid", line.c_str());
}

// Every driver the same way: the common snapshot, one line.
void print_driver(const drivers::DriverStatus& s) {
  char line[512];
  drivers::format_status(s, line, sizeof line);
  std::fprintf(stderr, "inspection-mav: driver %s\n", line);
}

void print_status(const std::vector<std::unique_ptr<firmware::LoopThread>>& loops) {
  for (const auto& l : loops) {
    const firmware::LoopStatus& s = l->status();
    std::fprintf(stderr,
                 "inspection-mav: %-10s cycles %llu overruns %llu resyncs %llu lateness p50 %.0f us p99 %.0f us "
                 "max %.0f us, exec max %.0f us%s\n",
                 l->executive().name().c_str(), static_cast<unsigned long long>(s.cycles),
                 static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.resyncs),
                 static_cast<double>(s.lateness_p50) * 1e-3, static_cast<double>(s.lateness_p99) * 1e-3,
                 static_cast<double>(s.lateness_max) * 1e-3, static_cast<double>(s.exec_max) * 1e-3,
                 s.realtime ? ", SCHED_FIFO" : "");
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (const int rc = parse_args(argc, argv, opt); rc != 0) return rc < 0 ? 0 : rc;
  // The vehicle description: --vehicle FILE, or the one compiled into the image.
  firmware::VehicleDescription vehicle;
  if (opt.vehicle.empty()) {
    vehicle = firmware::builtin_vehicle();
  } else {
    auto v = firmware::read_vehicle_description(opt.vehicle);
    if (!v) {
      std::fprintf(stderr, "inspection-mav: %s\n", v.error().message().c_str());
      return 2;
    }
    vehicle = v.value();
  }
  if (opt.print_config) {
    std::fputs(firmware::vehicle_yaml(vehicle).c_str(), stdout);
    return 0;
  }
  if (opt.asctec.empty()) opt.asctec = vehicle.autopilot.port;
  if (opt.urg.empty()) opt.urg = vehicle.scanner.port;
  if (opt.camera.empty()) opt.camera = vehicle.camera.device;

  // Block the stop signals in every thread; this one waits for them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  print_version();
  hal::posix::MonotonicClock clock;
  std::vector<std::unique_ptr<firmware::LoopThread>> loops;
  for (const LoopSpec& spec : kLoops) {
    hal::posix::RealtimeConfig rt;
    if (opt.realtime) {
      rt.fifo_priority = spec.fifo_priority;
      rt.lock_memory = true;
      rt.prefault_stack = 256 * 1024;
    }
    loops.push_back(std::make_unique<firmware::LoopThread>(spec.name, clock, spec.rate_hz, rt));
  }
  // Rings from the drivers to the estimation loop, buffers from it onwards.
  namespace el = estimation::loop;
  auto attitude = std::make_unique<hal::SpscRing<msg::AttitudeSample>>(256);
  auto imu = std::make_unique<hal::SpscRing<msg::ImuSample>>(512);
  auto baro = std::make_unique<hal::SpscRing<msg::HeightSample>>(256);
  auto scans = std::make_unique<hal::SpscRing<msg::LaserScan>>(8);
  auto to_control = std::make_unique<hal::TripleBuffer<msg::VehicleEstimate>>(msg::VehicleEstimate{});
  auto health = std::make_unique<hal::TripleBuffer<estimation::fusion::FusedEstimate>>(estimation::fusion::FusedEstimate{});
  std::unique_ptr<el::LogWriter> log;
  if (!opt.log.empty()) {
    log = std::make_unique<el::LogWriter>(opt.log);
    if (!log->ok()) {
      std::fprintf(stderr, "inspection-mav: estimator log: %s\n", log->error().c_str());
      return 1;
    }
  }
  // The camera odometer, when the camera's calibration is given.
  std::unique_ptr<el::GroundCameraWorker> camera_worker;
  auto camera_increments = std::make_unique<hal::SpscRing<estimation::fusion::OdometryInput>>(32);
  hal::replay::CameraCalibration calibration = vehicle.camera.calibration;
  if (!opt.camera_calibration.empty()) {
    if (opt.camera_calibration != "vehicle") {
      auto c = hal::replay::read_camera_yaml(opt.camera_calibration);
      if (!c) {
        std::fprintf(stderr, "inspection-mav: %s\n", c.error().message().c_str());
        return 1;
      }
      calibration = c.value();
    }
    camera_worker = std::make_unique<el::GroundCameraWorker>(calibration, calibration.T_BS,
                                                             estimation::vo::OdometerConfig::defaults(),
                                                             *camera_increments);
  }
  const drivers::urg::UrgDriverConfig urg_config = firmware::urg_config(vehicle);
  const estimation::fusion::FusionConfig fusion_config =
      firmware::flight_fusion_config(vehicle, camera_worker != nullptr);
  // The laser worker: takes the URG driver's scans on its own thread.
  auto laser_increments = std::make_unique<hal::SpscRing<estimation::fusion::OdometryInput>>(16);
  auto mirror_heights = std::make_unique<hal::SpscRing<estimation::fusion::HeightInput>>(16);
  auto laser_worker = std::make_unique<el::LaserOdometryWorker>(fusion_config, *scans, *laser_increments,
                                                                *mirror_heights);
  el::LoopOutputs loop_outputs{to_control.get(), health.get(), log ? &log->ring() : nullptr};
  loop_outputs.laser_attitude = &laser_worker->attitude_in();
  if (camera_worker) {
    loop_outputs.camera_attitude = &camera_worker->attitude_in();
    loop_outputs.camera_imu = &camera_worker->imu_in();
    loop_outputs.camera_height = &camera_worker->height_in();
  }
  auto estimation = std::make_unique<el::EstimationLoop>(
      fusion_config,
      el::LoopSources{attitude.get(), imu.get(), baro.get(), laser_increments.get(),
                      camera_worker ? camera_increments.get() : nullptr, nullptr, nullptr, mirror_heights.get()},
      loop_outputs);
  loops[0]->executive().add_step("fuse", [&estimation](const hal::Tick& t) { estimation->step(t); });
  std::uint64_t estimates_valid = 0;  // written by the control thread only
  loops[1]->executive().add_step("read-estimate", [&to_control, &estimates_valid](const hal::Tick&) {
    if (to_control->read().position_valid) ++estimates_valid;
  });

  hal::posix::PosixSerialPort asctec_port, urg_port;
  drivers::asctec::AsctecLinkConfig asctec_config = firmware::asctec_config(vehicle);
  asctec_config.path = opt.asctec;
  drivers::urg::UrgDriverConfig urg_run = urg_config;
  urg_run.path = opt.urg;
  drivers::asctec::AsctecLink asctec(asctec_port, clock, asctec_config,
                                     drivers::asctec::AsctecSinks{attitude.get(), imu.get(), baro.get()});
  drivers::urg::UrgDriver urg(urg_port, clock, urg_run, *scans);
  hal::posix::V4l2VideoDevice video;
  drivers::ueye::CameraConfig camera_config;
  camera_config.device_path = opt.camera;
  camera_config.width = static_cast<std::uint32_t>(calibration.width);
  camera_config.height = static_cast<std::uint32_t>(calibration.height);
  camera_config.frame_rate_hz = calibration.rate_hz;
  drivers::ueye::UeyeCamera camera(video, clock, camera_config);
  // The camera thread: each frame waits for its attitude, then goes through the odometer.
  std::atomic<bool> camera_stop{false};
  std::thread camera_thread;
  // The laser thread: each scan waits for its attitude, then goes through the
  // laser odometer and the mirror heights; sleeps when there is none.
  std::atomic<bool> laser_stop{false};
  std::thread laser_thread;
  if (log) log->start();
  if (opt.devices) {
    asctec.start();
    urg.start();
    laser_thread = std::thread([&laser_worker, &laser_stop] {
      while (!laser_stop.load(std::memory_order_acquire))
        if (laser_worker->process_ready() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    });
    if (camera_worker) {
      camera.start();
      camera_thread = std::thread([&camera, &camera_worker, &camera_stop] {
        while (!camera_stop.load(std::memory_order_acquire)) {
          std::optional<drivers::ueye::FrameHandle> h = camera.take_frame();
          if (!h) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            continue;
          }
          const drivers::ueye::FrameView& v = h->view();
          const el::CameraFrame f{v.time, cv::Mat(static_cast<int>(v.height), static_cast<int>(v.width), CV_8UC1,
                                                  const_cast<std::uint8_t*>(v.data), v.stride)};
          while (camera_worker->process(f) == el::GroundCameraWorker::Result::waiting &&
                 !camera_stop.load(std::memory_order_acquire))
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
          h->release();
        }
      });
    }
  }
  for (auto& l : loops) l->start();
  std::fprintf(stderr, "inspection-mav: running %zu loops%s; SIGINT or SIGTERM stops\n", loops.size(),
               opt.devices ? (", drivers on " + opt.asctec + " and " + opt.urg).c_str() : ", no drivers");

  const hal::TimeNs start = clock.now();
  const hal::TimeNs stop_at = opt.run_for_s > 0 ? start + hal::from_seconds(opt.run_for_s) : 0;
  const hal::TimeNs status_period = opt.status_period_s > 0 ? hal::from_seconds(opt.status_period_s) : 0;
  hal::TimeNs next_status = status_period ? start + status_period : 0;
  int received = 0;
  for (;;) {
    // Wake at the nearer of the next status line and the stop time.
    hal::TimeNs wake = start + 3600 * hal::kNsPerS;
    if (next_status && next_status < wake) wake = next_status;
    if (stop_at && stop_at < wake) wake = stop_at;
    const hal::TimeNs wait = wake - clock.now();
    timespec ts{};
    if (wait > 0) {
      ts.tv_sec = static_cast<time_t>(wait / hal::kNsPerS);
      ts.tv_nsec = static_cast<long>(wait % hal::kNsPerS);
    }
    const int sig = sigtimedwait(&stop_signals, nullptr, &ts);
    if (sig > 0) {
      received = sig;
      break;
    }
    const hal::TimeNs now = clock.now();
    if (stop_at && now >= stop_at) break;
    if (next_status && now >= next_status) {
      print_status(loops);
      print_health(health->read());
      if (opt.devices) {
        print_driver(urg.driver_status());
        print_driver(asctec.driver_status());
        if (camera_worker) print_driver(camera.driver_status());
      }
      next_status += status_period;
    }
  }
  for (auto& l : loops) l->stop_and_join();
  camera_stop.store(true, std::memory_order_release);
  if (camera_thread.joinable()) camera_thread.join();
  laser_stop.store(true, std::memory_order_release);
  if (laser_thread.joinable()) laser_thread.join();
  camera.stop();
  asctec.stop();
  urg.stop();
  estimation->flush_log();
  if (log) log->stop();
  print_status(loops);
  print_health(health->read());
  if (opt.devices) {
    print_driver(urg.driver_status());
    print_driver(asctec.driver_status());
    if (camera_worker) print_driver(camera.driver_status());
  }
  const drivers::urg::UrgStatus us = urg.status();
  const drivers::asctec::AsctecLinkStatus as = asctec.status();
  std::fprintf(stderr, "inspection-mav: drivers: urg %s, %llu scans; asctec %llu frames; estimation %llu samples, "
               "log blocks %llu (dropped %llu); control read %llu valid estimates\n",
               drivers::urg::to_string(us.state), static_cast<unsigned long long>(us.scans),
               static_cast<unsigned long long>(as.frames),
               static_cast<unsigned long long>(estimation->counters().samples),
               static_cast<unsigned long long>(estimation->counters().log_blocks),
               static_cast<unsigned long long>(estimation->counters().log_blocks_dropped),
               static_cast<unsigned long long>(estimates_valid));
  {
    const el::LaserWorkerCounters& lc = laser_worker->counters();
    std::fprintf(stderr,
                 "inspection-mav: laser odometer: %llu scans, %llu processed, %llu valid, %llu stale attitude, "
                 "%llu invalid, %llu outputs lost\n",
                 static_cast<unsigned long long>(lc.scans), static_cast<unsigned long long>(lc.processed),
                 static_cast<unsigned long long>(lc.valid), static_cast<unsigned long long>(lc.stale_attitude),
                 static_cast<unsigned long long>(lc.invalid_scans), static_cast<unsigned long long>(lc.output_full));
  }
  if (camera_worker) {
    const el::GroundCameraCounters& cc = camera_worker->counters();
    std::fprintf(stderr, "inspection-mav: camera odometer: %llu frames, %llu processed, %llu valid, %llu dropped\n",
                 static_cast<unsigned long long>(cc.frames), static_cast<unsigned long long>(cc.processed),
                 static_cast<unsigned long long>(cc.valid), static_cast<unsigned long long>(cc.dropped_no_attitude));
  }
  std::fprintf(stderr, "inspection-mav: stopped (%s), all loops joined\n",
               received ? strsignal(received) : "run time elapsed");
  return 0;
}
