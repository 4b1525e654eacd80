#include "hal/sim/world/sim_world.hpp"

#include <stdexcept>

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>

#include "hal/sim/camera/sequence.hpp"

namespace hal::sim::world {

namespace emu_cam = emulators::camera;
namespace emu_can = emulators::dronecan;

const char* to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::camera_black: return "camera-black";
    case FaultKind::floor_textureless: return "floor-textureless";
    case FaultKind::laser_unplugged: return "laser-unplugged";
    case FaultKind::tracker_lost: return "tracker-lost";
    case FaultKind::autopilot_corrupt: return "autopilot-corrupt";
    case FaultKind::battery_low: return "battery-low";
    case FaultKind::serial_switch_off: return "serial-switch-off";
    case FaultKind::autopilot_unplugged: return "autopilot-unplugged";
  }
  return "?";
}

namespace {

bool calm(const DisturbanceParams& d) {
  return d.mean_wind.isZero() && d.turbulence_sigma == 0.0 && d.gust_count == 0;
}

SimVehicleConfig vehicle_config(const SimWorldConfig& c) {
  SimVehicleConfig v = c.vehicle;
  if (c.wind && calm(v.disturbance)) {
    const DisturbanceParams w = standard_hold_wind();
    v.disturbance.mean_wind = w.mean_wind;
    v.disturbance.turbulence_sigma = w.turbulence_sigma;
    v.disturbance.turbulence_tau = w.turbulence_tau;
    v.disturbance.gusts = w.gusts;
    v.disturbance.gust_count = w.gust_count;
  }
  if (!c.wind) {
    v.disturbance.mean_wind.setZero();
    v.disturbance.turbulence_sigma = 0.0;
    v.disturbance.gust_count = 0;
  }
  return v;
}

laser::CargoHold hold_for(const SimWorldConfig& c) {
  laser::HoldSpec spec = c.hold;
  spec.seed = hal::kit::stream_seed(c.seed, 11);
  return laser::make_hold_in_box(spec, c.vehicle.hold.min, c.vehicle.hold.max, c.path);
}

double default_value(FaultKind k) {
  switch (k) {
    case FaultKind::floor_textureless: return 128.0;
    case FaultKind::autopilot_corrupt: return 0.1;
    case FaultKind::battery_low: return 0.1;
    default: return 0.0;
  }
}

Eigen::Matrix3d rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

constexpr std::size_t idx(FaultKind k) { return static_cast<std::size_t>(k); }

}  // namespace

DisturbanceParams standard_hold_wind() {
  DisturbanceParams d;
  d.mean_wind = Eigen::Vector3d(1.0, 0.0, 0.0);
  d.turbulence_sigma = 0.5;
  d.gusts[0] = {20.0, 4.0, Eigen::Vector3d(0.0, 2.5, 0.0)};
  d.gusts[1] = {45.0, 3.0, Eigen::Vector3d(-2.5, 0.0, 0.0)};
  d.gust_count = 2;
  return d;
}

SimWorld::SimWorld(const SimWorldConfig& config, VirtualClock& clock)
    : cfg_(config),
      clock_(clock),
      start_(clock.now()),
      vehicle_(vehicle_config(config), hal::kit::stream_seed(config.seed, 1), clock.now()),
      hold_(hold_for(config)),
      scanner_(config.scanner.model),
      scan_seed_(hal::kit::stream_seed(config.seed, 24)),
      autopilot_(config.autopilot.sensors, hal::kit::stream_seed(config.seed, 21)),
      baro_(config.autopilot.baro, hal::kit::stream_seed(config.seed, 22)),
      tracker_(config.tracker, hal::kit::stream_seed(config.seed, 23)),
      tracker_period_(period_from_hz(config.tracker.rate_hz)),
      next_tracker_(clock.now()),
      intrinsics_(config.camera.intrinsics),
      T_BC_(config.camera.T_BC),
      urg_link_(clock, config.scanner.path, config.scanner.baud),
      asctec_link_(clock, config.autopilot.path, config.autopilot.baud) {
  if (!cfg_.autopilot.reads) {
    throw std::invalid_argument("SimWorld: autopilot.reads (how the ARM7 reads a CTRL_INPUT) is required");
  }
  vehicle_.place_on_floor(cfg_.start_x, cfg_.start_y, cfg_.start_yaw);

  const CameraSetup& cs = cfg_.camera;
  auto texture = std::make_shared<const camera::FloorTexture>(
      camera::mirror_tile(camera::make_synthetic_texture(cs.texture_size, cs.texture_seed)), cs.metres_per_texel);
  renderer_ = std::make_unique<camera::FastFloorRenderer>(intrinsics_, texture);
  for (const WorldFault& f : cfg_.faults) {
    if (f.kind != FaultKind::floor_textureless || flat_renderer_) continue;
    const double grey = f.value >= 0 ? f.value : default_value(f.kind);
    const cv::Mat flat(64, 64, CV_8UC1, cv::Scalar(std::clamp(grey, 0.0, 255.0)));
    flat_renderer_ = std::make_unique<camera::FastFloorRenderer>(
        intrinsics_, std::make_shared<const camera::FloorTexture>(flat, cs.metres_per_texel));
  }

  const TimeNs now = clock.now();
  UrgEmulatorConfig urg_cfg;
  urg_cfg.link_path = cfg_.scanner.path;
  urg_ = std::make_unique<UrgEmulator>(urg_cfg, [this](std::uint64_t index, std::uint16_t* values, std::size_t n) {
    fill_scan(index, values, n);
  });
  urg_->attach(urg_link_.device(), now);

  asctec_ = std::make_unique<AsctecEmulator>(cfg_.autopilot.path, [this](TimeNs t) { return autopilot_state(t); });
  asctec_->set_command_sink([this](const AsctecReceivedCommand& c, TimeNs t) {
    vehicle_.command(cfg_.autopilot.reads(c), t);
    ++counters_.commands;
  });
  asctec_->attach(asctec_link_.device(), now);

  camera_ = std::make_unique<emu_cam::V4l2CameraEmulator>(
      clock, cs.path, [this](const emu_cam::CaptureSettings& s, std::span<std::uint8_t> image) { render(s, image); });

  const CanSetup& can = cfg_.can;
  can_bus_ = std::make_unique<VirtualCanBus>(can.interface_name, clock);
  battery_ep_ = can_bus_->endpoint();
  rangefinder_ep_ = can_bus_->endpoint();
  battery_ = std::make_unique<emu_can::BatteryEmulator>(*battery_ep_, clock, can.interface_name, can.battery_node,
                                                        [this](TimeNs) {
                                                          const BatteryParams& b = vehicle_.config().battery;
                                                          emu_can::BatteryState s;
                                                          s.voltage = static_cast<float>(vehicle_.battery_voltage());
                                                          s.current = static_cast<float>(vehicle_.battery_current());
                                                          s.full_wh = static_cast<float>(b.capacity_ah * b.v_nominal);
                                                          const double soc = std::clamp(vehicle_.state_of_charge(), 0.0, 1.0);
                                                          s.remaining_wh = static_cast<float>(soc * b.capacity_ah * b.v_nominal);
                                                          s.state_of_charge_pct = static_cast<std::uint8_t>(std::lround(soc * 100.0));
                                                          return s;
                                                        });
  rangefinder_ = std::make_unique<emu_can::RangefinderEmulator>(
      *rangefinder_ep_, clock, can.interface_name, can.rangefinder_node, [this](TimeNs t) {
        const TruthState& s = vehicle_.truth();
        emu_can::RangeState r;
        // Along the body's -z from the vehicle to the floor.
        const double c = std::cos(s.roll) * std::cos(s.pitch);
        const double h = s.position.z() - vehicle_.config().hold.min.z();
        const double range = c > 0.1 ? h / c : std::numeric_limits<double>::infinity();
        r.range = static_cast<float>(std::min(range, cfg_.can.rangefinder_max_m));
        r.reading_type = range < cfg_.can.rangefinder_min_m ? 2 : range > cfg_.can.rangefinder_max_m ? 3 : 1;
        r.timestamp_us = static_cast<std::uint64_t>((t - start_) / 1000);
        return r;
      });

  fault_phase_.assign(cfg_.faults.size(), 0);
}

SimWorld::~SimWorld() = default;

Eigen::Isometry3d SimWorld::body_pose() const {
  const TruthState& s = vehicle_.truth();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation(s.roll, s.pitch, s.yaw);
  T.translation() = s.position;
  return T;
}

void SimWorld::begin(const WorldFault& f, TimeNs now) {
  const std::size_t k = idx(f.kind);
  active_[k] = true;
  value_[k] = f.value >= 0 ? f.value : default_value(f.kind);
  switch (f.kind) {
    case FaultKind::laser_unplugged:
      // Unplugged, and plugged back (power-cycled) when the duration is up.
      urg_->disconnect_for(f.duration_s > 0 ? from_seconds(f.duration_s) : std::numeric_limits<TimeNs>::max() / 4);
      break;
    case FaultKind::autopilot_corrupt: asctec_->corrupt_fraction(value_[k]); break;
    case FaultKind::battery_low: vehicle_.set_state_of_charge(value_[k]); break;
    case FaultKind::serial_switch_off: vehicle_.set_serial_enabled(false, now); break;
    case FaultKind::autopilot_unplugged: asctec_link_.device().unplug(); break;
    case FaultKind::camera_black:
    case FaultKind::floor_textureless:
    case FaultKind::tracker_lost: break;  // read where the data is made
  }
}

void SimWorld::end(const WorldFault& f, TimeNs now) {
  active_[idx(f.kind)] = false;
  switch (f.kind) {
    case FaultKind::autopilot_corrupt: asctec_->corrupt_fraction(0.0); break;
    case FaultKind::serial_switch_off: vehicle_.set_serial_enabled(true, now); break;
    case FaultKind::autopilot_unplugged: asctec_link_.device().plug(); break;
    default: break;  // the URG plugs itself back; a drained battery stays drained
  }
}

void SimWorld::apply_faults(TimeNs now) {
  for (std::size_t i = 0; i < cfg_.faults.size(); ++i) {
    const WorldFault& f = cfg_.faults[i];
    const TimeNs at = start_ + from_seconds(f.at_s);
    if (fault_phase_[i] == 0 && now >= at) {
      fault_phase_[i] = 1;
      begin(f, now);
    }
    if (fault_phase_[i] == 1 && f.duration_s > 0 && now >= at + from_seconds(f.duration_s)) {
      fault_phase_[i] = 2;
      end(f, now);
    }
  }
}

void SimWorld::advance_vehicle(TimeNs now) {
  while (cfg_.tracker.rate_hz > 0 && next_tracker_ <= now) {
    vehicle_.advance_to(next_tracker_);
    TrackerFix fix;
    if (tracker_.sample(vehicle_.truth(), fault_active(FaultKind::tracker_lost), fix)) {
      if (in_flight_count_ < kTrackerQueue) {
        in_flight_[(in_flight_head_ + in_flight_count_) % kTrackerQueue] = fix;
        ++in_flight_count_;
      } else {
        ++counters_.tracker_fixes_dropped;
      }
    }
    next_tracker_ += tracker_period_;
  }
  vehicle_.advance_to(now);
}

void SimWorld::step(TimeNs now) {
  clock_.advance_to(now);
  now = clock_.now();
  ++counters_.steps;
  apply_faults(now);
  advance_vehicle(now);
  urg_->step(now);
  asctec_->step(now);
  if (asctec_->emergency_stops() != estops_seen_) {
    estops_seen_ = asctec_->emergency_stops();
    vehicle_.stop_motors();
  }
  battery_->step();
  rangefinder_->step();
  while (in_flight_count_ > 0 && in_flight_[in_flight_head_].arrival <= now) {
    if (delivered_count_ < kTrackerQueue) {
      delivered_[(delivered_head_ + delivered_count_) % kTrackerQueue] = in_flight_[in_flight_head_];
      ++delivered_count_;
      ++counters_.tracker_fixes;
    } else {
      ++counters_.tracker_fixes_dropped;
    }
    in_flight_head_ = (in_flight_head_ + 1) % kTrackerQueue;
    --in_flight_count_;
  }
}

bool SimWorld::pop_tracker_fix(TrackerFix& out) noexcept {
  if (delivered_count_ == 0) return false;
  out = delivered_[delivered_head_];
  delivered_head_ = (delivered_head_ + 1) % kTrackerQueue;
  --delivered_count_;
  return true;
}

void SimWorld::fill_scan(std::uint64_t index, std::uint16_t* values, std::size_t steps) {
  ++counters_.scans;
  const replay::ScanRecord rec = scanner_.scan(hold_, vehicle_.truth().t, body_pose(), hal::kit::stream_seed(scan_seed_, index));
  for (std::size_t i = 0; i < steps; ++i) {
    const float r = i < rec.ranges.size() ? rec.ranges[i] : std::numeric_limits<float>::quiet_NaN();
    // No return: the URG's error code 0 (below dmin, as the driver reads it).
    values[i] = std::isfinite(r) ? static_cast<std::uint16_t>(std::clamp<long>(std::lround(static_cast<double>(r) * 1000.0), 20, 5600)) : 0;
  }
}

AsctecVehicleState SimWorld::autopilot_state(TimeNs now) {
  const TruthState& s = vehicle_.truth();
  const double dt = last_autopilot_t_ >= 0 && now > last_autopilot_t_ ? to_seconds(now - last_autopilot_t_) : 0.0;
  last_autopilot_t_ = now;
  const AutopilotReading r = autopilot_.sample(s, dt);
  AsctecVehicleState st;
  st.roll_rad = r.roll;
  st.pitch_rad = r.pitch;
  st.yaw_rad = r.yaw;
  for (int i = 0; i < 3; ++i) {
    st.gyro_rad_s[static_cast<std::size_t>(i)] = r.gyro[i];
    st.acc_m_s2[static_cast<std::size_t>(i)] = r.acc[i];
  }
  st.height_m = baro_.sample(s, dt);
  st.climb_rate_m_s = s.velocity.z();
  st.battery_v = vehicle_.battery_voltage();
  st.flying = s.motors_on && !s.on_ground;
  st.motors_on = s.motors_on ? 1 : 0;
  st.rc_in[4] = serial_switch_on() ? 4095 : 0;
  return st;
}

void SimWorld::render(const emu_cam::CaptureSettings& s, std::span<std::uint8_t> image) {
  ++counters_.frames_rendered;
  if (fault_active(FaultKind::camera_black)) {
    for (std::uint32_t v = 0; v < s.height; ++v) std::fill_n(image.data() + std::size_t{v} * s.stride, s.width, 0);
    return;
  }
  const CameraSetup& cs = cfg_.camera;
  camera::SensorEffects fx;
  const double exposure_ms = static_cast<double>(s.exposure) / static_cast<double>(kNsPerMs);
  fx.gain = exposure_ms / cs.reference_exposure_ms * (1.0 + s.gain / 50.0);
  fx.vignetting = cs.vignetting;
  fx.noise_sigma = cs.noise_sigma;
  fx.noise_seed = hal::kit::stream_seed(hal::kit::stream_seed(cfg_.seed, 25), s.sequence);
  const Eigen::Isometry3d T_WC = body_pose() * T_BC_;
  camera::FastFloorRenderer& r =
      fault_active(FaultKind::floor_textureless) && flat_renderer_ ? *flat_renderer_ : *renderer_;
  if (s.width != static_cast<std::uint32_t>(intrinsics_.width) ||
      s.height != static_cast<std::uint32_t>(intrinsics_.height)) {
    // The driver asked for another size: the renderer draws the sensor's; black.
    for (std::uint32_t v = 0; v < s.height; ++v) std::fill_n(image.data() + std::size_t{v} * s.stride, s.width, 0);
    return;
  }
  r.render(T_WC, fx, image, s.stride);
}

}  // namespace hal::sim::world
