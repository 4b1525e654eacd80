#include "firmware/sim/replay_hil.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include <opencv2/imgcodecs.hpp>

#include "estimation/evaluation/metrics.hpp"
#include "firmware/topology.hpp"
#include "hal/lockstep_schedule.hpp"
#include "hal/replay/interpolation.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"
#include "hal/sim/emulators/camera/v4l2_camera_emulator.hpp"
#include "hal/sim/emulators/urg/urg_emulator.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

namespace firmware::sim {

namespace ef = estimation::fusion;
namespace ev = estimation::evaluation;
using hal::TimeNs;

namespace {

// The index of the sample nearest t in a time-ordered vector (by member t).
template <class T>
std::size_t nearest(const std::vector<T>& v, TimeNs t) {
  const auto it = std::lower_bound(v.begin(), v.end(), t, [](const T& s, TimeNs x) { return s.t < x; });
  if (it == v.begin()) return 0;
  if (it == v.end()) return v.size() - 1;
  const auto prev = it - 1;
  return static_cast<std::size_t>((t - prev->t <= it->t - t ? prev : it) - v.begin());
}

// The latest sample at or before t (the first one before the stream starts).
template <class T>
std::size_t latest(const std::vector<T>& v, TimeNs t) {
  const auto it = std::upper_bound(v.begin(), v.end(), t, [](TimeNs x, const T& s) { return x < s.t; });
  return it == v.begin() ? 0 : static_cast<std::size_t>(it - v.begin()) - 1;
}

// The vehicle's fusion (the driver's beam numbering), with the sources the
// dataset has and the caller leaves on, as fusion_replay switches them.
ef::FusionConfig replay_fusion(const hal::replay::Dataset& d, const ReplayHilOptions& o) {
  ef::FusionConfig c = flight_fusion_config(o.vehicle, true);
  const ef::FusionConfig r = tools::fusion_config_for(d, o.sources);
  c.enabled = r.enabled;
  return c;
}

}  // namespace

hal::kit::Result<ReplayHilReport> run_replay_hil(const hal::replay::Dataset& d, const ReplayHilOptions& o) {
  if (d.attitude.empty()) return hal::replay::ReadError{d.root, 0, "the dataset has no attitude0 stream"};
  if (d.groundtruth.empty()) return hal::replay::ReadError{d.root, 0, "the dataset has no ground truth to score against"};
  const auto wall0 = std::chrono::steady_clock::now();
  const TimeNs t0 = std::max(d.groundtruth.front().t, d.attitude.front().t);
  const TimeNs t_end = std::min(d.groundtruth.back().t, d.attitude.back().t);
  if (t_end <= t0) return hal::replay::ReadError{d.root, 0, "the attitude and ground truth do not overlap"};
  const bool camera = o.sources.ground_camera && !d.frames.empty();

  // The pressure height the ARM7 reports: baro0, else the onboard height stream.
  std::vector<hal::replay::HeightSample> heights;
  if (!d.baro.empty()) {
    for (const auto& b : d.baro) heights.push_back({b.t, b.height});
  } else {
    heights = d.height;
  }

  hal::VirtualClock clock(t0);
  ReplayHilReport rep;

  // The devices: the emulators on lockstep cables, fed from the dataset.
  hal::sim::SerialLink urg_link(clock, "/dev/ttyACM0", 12'000'000);
  hal::sim::SerialLink asctec_link(clock, o.vehicle.autopilot.port, o.vehicle.autopilot.baud);
  hal::sim::UrgEmulatorConfig urg_cfg;
  urg_cfg.link_path = urg_link.path();
  hal::sim::UrgEmulator urg(urg_cfg, [&](std::uint64_t, std::uint16_t* v, std::size_t n) {
    std::fill_n(v, n, std::uint16_t{0});
    if (d.scans.empty()) return;
    const hal::replay::ScanRecord& s = d.scans[nearest(d.scans, clock.now())];
    const std::size_t beams = std::min(n, s.ranges.size());  // scan0's beam i is the device's step i
    for (std::size_t i = 0; i < beams; ++i) {
      const float r = s.ranges[i];
      v[i] = std::isfinite(r) ? static_cast<std::uint16_t>(std::clamp<long>(std::lround(static_cast<double>(r) * 1000.0), 20, 5600)) : 0;
    }
    ++rep.scans_sent;
  });
  urg.attach(urg_link.device(), clock.now());
  hal::sim::AsctecEmulator asctec(asctec_link.path(), [&](TimeNs now) {
    hal::sim::AsctecVehicleState s;
    if (const auto a = hal::replay::attitude_at(d.attitude, now)) {
      s.roll_rad = a->roll;
      s.pitch_rad = a->pitch;
      s.yaw_rad = a->yaw;
    } else {
      const hal::replay::AttitudeSample& n = d.attitude[nearest(d.attitude, now)];
      s.roll_rad = n.roll;
      s.pitch_rad = n.pitch;
      s.yaw_rad = n.yaw;
    }
    if (!d.imu.empty()) {
      const hal::replay::ImuSample& m = d.imu[latest(d.imu, now)];
      for (int i = 0; i < 3; ++i) {
        s.gyro_rad_s[static_cast<std::size_t>(i)] = m.gyro(i);
        s.acc_m_s2[static_cast<std::size_t>(i)] = m.accel(i);
      }
    }
    if (!heights.empty()) {
      const auto h = hal::replay::height_at(heights, now);
      s.height_m = h ? *h : heights[nearest(heights, now)].height;
    }
    s.flying = true;
    s.motors_on = 1;
    return s;
  });
  asctec.attach(asctec_link.device(), clock.now());
  // The camera: each capture the recorded frame nearest its time.
  std::size_t loaded_index = static_cast<std::size_t>(-1);
  cv::Mat loaded;
  hal::sim::emulators::camera::V4l2CameraEmulator cam_emu(
      clock, o.vehicle.camera.device,
      [&](const hal::sim::emulators::camera::CaptureSettings& s, std::span<std::uint8_t> image) {
        ++rep.frames_captured;
        const std::size_t k = nearest(d.frames, s.time);
        if (k != loaded_index) {
          loaded = cv::imread(d.frames[k].path, cv::IMREAD_GRAYSCALE);
          loaded_index = k;
        }
        if (loaded.empty() || loaded.cols != static_cast<int>(s.width) || loaded.rows < static_cast<int>(s.height)) {
          if (rep.frames_unusable++ == 0) {
            rep.first_unusable = d.frames[k].path + (loaded.empty() ? ": cannot read image"
                                                                    : ": " + std::to_string(loaded.cols) + " x " +
                                                                          std::to_string(loaded.rows) + ", the camera's " +
                                                                          std::to_string(s.width) + " x " +
                                                                          std::to_string(s.height));
          }
        }
        for (std::uint32_t row = 0; row < s.height; ++row) {
          std::uint8_t* out = image.data() + std::size_t{row} * s.stride;
          if (loaded.empty() || loaded.cols != static_cast<int>(s.width) || static_cast<int>(row) >= loaded.rows) {
            std::memset(out, 0, s.width);  // unreadable or another size: black
          } else {
            std::memcpy(out, loaded.ptr(static_cast<int>(row)), s.width);
          }
        }
      });

  // The flight image's topology on them, with the dataset's camera and the
  // sources switched as fusion_replay switches them.
  TopologyOptions topt;
  topt.vehicle = o.vehicle;
  if (!d.frames.empty()) topt.vehicle.camera.calibration = d.camera;
  topt.camera = camera;
  topt.fusion = replay_fusion(d, o);
  const auto g0 = hal::replay::pose_at(d.groundtruth, t0);
  const hal::replay::PoseSample& start = g0 ? *g0 : d.groundtruth.front();
  topt.initialise_at_start = true;
  topt.start_position = start.p;
  topt.start_yaw = hal::replay::rpy_from_quaternion(start.q).z();
  Devices dev;
  dev.asctec = &asctec_link.host();
  dev.asctec_path = asctec_link.path();
  dev.urg = &urg_link.host();
  dev.urg_path = urg_link.path();
  if (camera) {
    dev.video = &cam_emu;
    dev.camera_path = o.vehicle.camera.device;
  }
  Topology topo(clock, dev, topt);
  if (!topo.error().empty()) return hal::replay::ReadError{d.root, 0, topo.error()};

  hal::LockstepSchedule schedule(clock);
  std::size_t next_fix = 0;
  const bool tracker = o.sources.tracker;
  schedule.add("devices", hal::kNsPerMs, [&](const hal::Tick& t) {
    urg.step(t.now);
    asctec.step(t.now);
    while (tracker && next_fix < d.tracker.size() && d.tracker[next_fix].arrival <= t.now) {
      const hal::replay::TrackerFix& f = d.tracker[next_fix++];
      if (topo.tracker_in().try_push({f.t, f.p, f.sigma})) ++rep.tracker_fixes;
    }
  });
  topo.add_to(schedule);
  // Scored after the estimation loop's cycle at the same instant.
  tools::FusionReplayReport& r = rep.fusion;
  r.label = o.sources.label();
  std::size_t valid = 0;
  double next_progress = 1.0;
  const double total_s = hal::to_seconds(t_end - t0);
  schedule.add(
      "score", 10 * hal::kNsPerMs,
      [&](const hal::Tick& t) {
        const ef::FusedEstimate& e = topo.telemetry();
        ++r.steps;
        if (e.position_valid) ++valid;
        if (o.progress && hal::to_seconds(t.now - t0) >= next_progress) {
          o.progress(next_progress, total_s);
          next_progress += 1.0;
        }
        const auto g = hal::replay::pose_at(d.groundtruth, t.now);
        if (!g) return;
        r.estimate.push_back(
            ev::pose_from_xyz_rpy(t.now, e.position.x(), e.position.y(), e.position.z(), e.roll, e.pitch, e.yaw));
        r.truth.push_back({t.now, g->p, g->q});
        r.estimate_valid.push_back(e.position_valid);
        if (e.position_valid) r.max_error_m = std::max(r.max_error_m, (e.position - g->p).head<2>().norm());
      },
      t0 + 10 * hal::kNsPerMs);
  schedule.run_until(t_end);

  const ef::FusedEstimate& last = topo.telemetry();
  r.sources = last.sources;
  r.late_inputs = last.late_inputs;
  r.overflowed_inputs = last.overflowed_inputs;
  r.resets = last.reset_count;
  r.valid_fraction = r.steps ? static_cast<double>(valid) / static_cast<double>(r.steps) : 0.0;
  tools::score_valid_time(r);  // over the time the estimate claimed valid, as fusion_replay
  rep.scans_published = topo.urg().status().scans;
  rep.autopilot_frames = topo.asctec().status().frames;
  if (topo.camera_worker() != nullptr) rep.frames_processed = topo.camera_worker()->counters().processed;
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rep;
}

}  // namespace firmware::sim
