#include "firmware/topology.hpp"

#include <chrono>

#include "hal/kit/thread_guard.hpp"

namespace firmware {

namespace el = estimation::loop;

Topology::Topology(hal::Clock& clock, const Devices& devices, const TopologyOptions& options)
    : clock_(clock), options_(options) {
  const VehicleDescription& v = options_.vehicle;
  if (!options_.log_path.empty()) {
    log_ = std::make_unique<el::LogWriter>(options_.log_path);
    if (!log_->ok()) error_ = "estimator log: " + log_->error();
  }
  const bool camera = options_.camera && devices.video != nullptr;
  const hal::replay::CameraCalibration& calibration = v.camera.calibration;
  if (camera) {
    camera_worker_ = std::make_unique<el::GroundCameraWorker>(calibration, calibration.T_BS,
                                                              estimation::vo::OdometerConfig::defaults(),
                                                              camera_increments_);
  }
  if (devices.can != nullptr) {
    drivers::dronecan::NodeConfig nc;
    if (!devices.can_interface.empty()) nc.interface_name = devices.can_interface;
    can_node_ = std::make_unique<drivers::dronecan::DronecanNode>(*devices.can, clock_, nc);
  }

  // The laser worker takes the URG driver's scans; the estimation loop: every
  // ring in, the estimate and the health report out.
  estimation::fusion::FusionConfig fusion = flight_fusion_config(v, camera_worker_ != nullptr);
  fusion.enabled[static_cast<std::size_t>(estimation::fusion::Source::tracker)] = options_.tracker;
  if (options_.fusion) fusion = *options_.fusion;
  laser_worker_ = std::make_unique<el::LaserOdometryWorker>(fusion, scans_, laser_increments_, mirror_heights_);
  el::LoopOutputs out{&to_control_, &telemetry_, log_ && log_->ok() ? &log_->ring() : nullptr};
  out.laser_attitude = &laser_worker_->attitude_in();
  if (camera_worker_) {
    out.camera_attitude = &camera_worker_->attitude_in();
    out.camera_imu = &camera_worker_->imu_in();
    out.camera_height = &camera_worker_->height_in();
  }
  const el::LoopSources in{&attitude_,
                           &imu_,
                           &baro_,
                           &laser_increments_,
                           camera_worker_ ? &camera_increments_ : nullptr,
                           can_node_ ? &can_node_->range_samples() : nullptr,
                           &tracker_,
                           &mirror_heights_};
  estimation_ = std::make_unique<el::EstimationLoop>(fusion, in, out);
  if (options_.initialise_at_start) {
    estimation_->initialise(clock_.now(), options_.start_position, options_.start_yaw);
  }

  // The drivers.
  drivers::asctec::AsctecLinkConfig ac = asctec_config(v);
  if (!devices.asctec_path.empty()) ac.path = devices.asctec_path;
  drivers::urg::UrgDriverConfig uc = urg_config(v);
  if (!devices.urg_path.empty()) uc.path = devices.urg_path;
  drivers::asctec::AsctecSinks sinks;
  sinks.attitude = &attitude_;
  sinks.imu = &imu_;
  sinks.height = &baro_;
  sinks.battery = &battery_;
  sinks.flight_state = &flight_state_;
  asctec_ = std::make_unique<drivers::asctec::AsctecLink>(*devices.asctec, clock_, ac, sinks);
  urg_ = std::make_unique<drivers::urg::UrgDriver>(*devices.urg, clock_, uc, scans_);
  if (camera) {
    video_ = std::make_unique<hal::posix::V4l2VideoDevice>(*devices.video);
    drivers::ueye::CameraConfig cc;
    cc.device_path = devices.camera_path.empty() ? v.camera.device : devices.camera_path;
    cc.width = static_cast<std::uint32_t>(calibration.width);
    cc.height = static_cast<std::uint32_t>(calibration.height);
    cc.frame_rate_hz = calibration.rate_hz;
    camera_ = std::make_unique<drivers::ueye::UeyeCamera>(*video_, clock_, cc);
    if (!options_.catalog_dir.empty()) {
      CaptureLinkConfig kc;
      kc.folder = options_.catalog_dir;
      kc.mission = options_.mission_name;
      kc.wall_clock = options_.capture_wall_clock;
      kc.catalog.reserve_bytes = options_.catalog_reserve_bytes;
      kc.worker.max_width = cc.width;
      kc.worker.max_height = cc.height;
      auto link = CaptureLink::open(kc);
      if (link) capture_ = std::move(*link);
      else if (error_.empty()) error_ = "catalog: " + link.error().message();
    }
  } else if (!options_.catalog_dir.empty() && error_.empty()) {
    error_ = "catalog: the captures need the camera";
  }

  // The control loop's body.
  flight_ = std::make_unique<FlightControl>(options_.executive, options_.commander,
                                            FlightControlSources{&to_control_, &flight_state_, &battery_}, *asctec_,
                                            ac.scale);

  // The devices, as the status lines and the preflight name them.
  device_names_ = {"asctec", "urg"};
  device_paths_ = {ac.path, uc.path};
  if (camera_) {
    device_names_.push_back("camera");
    device_paths_.push_back(camera_->config().device_path);
  }
  if (can_node_) {
    device_names_.push_back("dronecan");
    device_paths_.push_back(devices.can_interface.empty() ? "can0" : devices.can_interface);
  }
  std::array<const char*, 8> names{};
  for (std::size_t i = 0; i < device_names_.size() && i < names.size(); ++i) names[i] = device_names_[i];
  flight_->set_device_names(names);
}

drivers::DriverStatus Topology::device_status(std::size_t i) const noexcept {
  const std::string_view n = device_names_[i];
  if (n == "asctec") return asctec_->driver_status();
  if (n == "urg") return urg_->driver_status();
  if (n == "camera") return camera_->driver_status();
  return can_node_->driver_status();
}

Topology::~Topology() {
  stop();
  stop_log();  // lockstep: the writer thread is the only one
}

bool Topology::camera_step() {
  if (!camera_ || !camera_worker_) return false;
  if (capture_) capture_->poll(clock_.now());
  if (!pending_frame_) {
    pending_frame_ = camera_->take_frame();
    if (!pending_frame_) return false;
    pending_frame_odometry_done_ = false;
  }
  const drivers::ueye::FrameView& f = pending_frame_->view();
  if (!pending_frame_odometry_done_) {
    // A view of the driver's buffer, not a copy (cv::Mat over the caller's pixels).
    const el::CameraFrame frame{f.time, cv::Mat(static_cast<int>(f.height), static_cast<int>(f.width), CV_8UC1,
                                                const_cast<std::uint8_t*>(f.data), f.stride)};
    if (camera_worker_->process(frame) == el::GroundCameraWorker::Result::waiting) return false;  // its attitude is not in yet
    pending_frame_odometry_done_ = true;
  }
  // The frame a capture request waits for, copied into the worker's slot with
  // the pose at its exposure time; false: that pose is not in yet.
  if (capture_ && !capture_->on_frame(f, clock_.now())) return false;
  pending_frame_->release();
  pending_frame_.reset();
  return true;
}

void Topology::start_loops() {
  hal::posix::RealtimeConfig rt_control, rt_estimation;
  if (options_.realtime) {
    rt_control.fifo_priority = kControlLoop.fifo_priority;
    rt_estimation.fifo_priority = kEstimationLoop.fifo_priority;
    rt_control.lock_memory = rt_estimation.lock_memory = true;
    rt_control.prefault_stack = rt_estimation.prefault_stack = 256 * 1024;
  }
  estimation_thread_ =
      std::make_unique<LoopThread>(kEstimationLoop.name, clock_, kEstimationLoop.rate_hz, rt_estimation);
  control_thread_ = std::make_unique<LoopThread>(kControlLoop.name, clock_, kControlLoop.rate_hz, rt_control);
  estimation_thread_->executive().add_step("fuse", [this](const hal::Tick& t) { fuse_step(t); });
  control_thread_->executive().add_step("flight", [this](const hal::Tick& t) { flight_step(t); });
  start_log();
  if (capture_) capture_->start();
}

void Topology::start_loops_only() {
  if (started_) return;
  started_ = true;
  start_loops();
  estimation_thread_->start();
  control_thread_->start();
}

void Topology::start() {
  if (started_) return;
  started_ = true;
  devices_started_ = true;
  start_loops();
  asctec_->start();
  urg_->start();
  if (can_node_) can_node_->start();
  if (camera_) {
    camera_->start();
    camera_stop_.store(false, std::memory_order_release);
    camera_thread_ = std::thread([this] {
      // An exception ends this thread, reported by name (hal/kit/thread_guard.hpp); the main thread stops.
      hal::kit::run_guarded("camera worker", [this] {
        while (!camera_stop_.load(std::memory_order_acquire)) {
          // Nothing came, or a frame waits for its attitude: look again shortly.
          if (!camera_step()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
      });
      if (pending_frame_) {
        pending_frame_->release();
        pending_frame_.reset();
      }
    });
  }
  laser_stop_.store(false, std::memory_order_release);
  laser_thread_ = std::thread([this] {
    hal::kit::run_guarded("laser worker", [this] {
      while (!laser_stop_.load(std::memory_order_acquire)) {
        if (laser_worker_->process_ready() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  });
  estimation_thread_->start();
  control_thread_->start();
}

void Topology::stop() {
  if (!started_) return;
  started_ = false;
  // The control loop first (nothing more is commanded), then the estimation
  // loop, then the camera pipeline and the drivers, the log last.
  control_thread_->stop_and_join();
  estimation_thread_->stop_and_join();
  laser_stop_.store(true, std::memory_order_release);
  if (laser_thread_.joinable()) laser_thread_.join();
  camera_stop_.store(true, std::memory_order_release);
  if (camera_thread_.joinable()) camera_thread_.join();
  stop_capture();
  if (devices_started_) {
    if (camera_) camera_->stop();
    if (can_node_) can_node_->stop();
    urg_->stop();
    asctec_->stop();
    devices_started_ = false;
  }
  stop_log();
}

void Topology::fuse_step(const hal::Tick& t) {
  estimation_->step(t);
  if (capture_) capture_->on_estimate(estimation_->core().estimate());
}

void Topology::flight_step(const hal::Tick& t) {
  flight_->step(t);
  if (capture_) {
    const control::MissionExecutive& e = flight_->executive();
    capture_->on_control(t.now, e.captures_requested(), e.waypoint_index());
  }
}

void Topology::stop_capture() {
  if (capture_) capture_->stop();
}

void Topology::start_log() {
  if (log_ && log_->ok() && !log_started_) {
    log_->start();
    log_started_ = true;
  }
}

void Topology::stop_log() {
  if (!log_started_) return;
  estimation_->flush_log();
  log_->stop();
  log_started_ = false;
}

void Topology::add_to(hal::LockstepSchedule& s, hal::TimeNs device_period) {
  // The log writer keeps its thread: it only moves finished blocks to the
  // file, so what it writes does not depend on when it runs.
  start_log();
  if (capture_) capture_->start();
  s.add("asctec", device_period, [this](const hal::Tick&) { asctec_->step(0); });
  s.add("urg", device_period, [this](const hal::Tick&) { urg_->step(0); });
  if (can_node_) s.add("dronecan", device_period, [this](const hal::Tick&) { can_node_->step(0); });
  if (camera_) {
    s.add("camera", device_period, [this](const hal::Tick&) {
      camera_->step(0);
      camera_step();
    });
  }
  s.add("laser", device_period, [this](const hal::Tick&) { laser_worker_->process_ready(); });
  s.add(kEstimationLoop.name, hal::period_from_hz(kEstimationLoop.rate_hz),
        [this](const hal::Tick& t) { fuse_step(t); });
  s.add(kControlLoop.name, hal::period_from_hz(kControlLoop.rate_hz), [this](const hal::Tick& t) { flight_step(t); });
}

void Topology::print_status(std::FILE* out) {
  char line[512];
  for (std::size_t i = 0; i < device_count(); ++i) {
    drivers::format_status(device_status(i), line, sizeof line);
    std::fprintf(out, "inspection-mav: driver %s on %s\n", line, device_paths_[i].c_str());
  }
  for (LoopThread* l : {estimation_thread_.get(), control_thread_.get()}) {
    if (l == nullptr) continue;
    const LoopStatus& st = l->status();
    std::fprintf(out,
                 "inspection-mav: loop %-10s cycles %llu overruns %llu resyncs %llu lateness p50 %.0f us p99 %.0f us "
                 "max %.0f us, exec max %.0f us%s\n",
                 l->executive().name().c_str(), static_cast<unsigned long long>(st.cycles),
                 static_cast<unsigned long long>(st.overruns), static_cast<unsigned long long>(st.resyncs),
                 static_cast<double>(st.lateness_p50) * 1e-3, static_cast<double>(st.lateness_p99) * 1e-3,
                 static_cast<double>(st.lateness_max) * 1e-3, static_cast<double>(st.exec_max) * 1e-3,
                 st.realtime ? ", SCHED_FIFO" : "");
  }
  if (capture_) std::fprintf(out, "inspection-mav: %s\n", capture_->status_line().c_str());
}

}  // namespace firmware
