#include "hal/sim/camera/sequence.hpp"

#include <cmath>
#include <functional>
#include <optional>
#include <random>

#include "hal/replay/interpolation.hpp"

namespace hal::sim::camera {

PinholeRadtan scaled_camera(const PinholeRadtan& full, double scale) {
  PinholeRadtan c = full;
  c.width = static_cast<int>(std::lround(full.width * scale));
  c.height = static_cast<int>(std::lround(full.height * scale));
  c.fu = full.fu * scale;
  c.fv = full.fv * scale;
  c.cu = (full.cu + 0.5) * scale - 0.5;
  c.cv = (full.cv + 0.5) * scale - 0.5;
  return c;
}

int paper_frame_count(const std::string& name) {
  if (name == "DS1") return 641;
  if (name == "DS2") return 1681;
  if (name == "DS3") return 2401;
  if (name == "DS4") return 2041;
  return 0;
}

namespace {

replay::CameraCalibration calibration(const PinholeRadtan& c, double rate, const Eigen::Isometry3d& T_BS) {
  replay::CameraCalibration k;
  static_cast<hal::kit::CameraModel&>(k) = c;
  k.rate_hz = rate;
  k.T_BS = T_BS;
  return k;
}

Eigen::Isometry3d T_WB_of(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = p;
  return T;
}

// Slow exposure changes (auto-exposure hunting), deterministic.
struct ExposureWander {
  double amp;
  double phase[3];
  double at(double t) const {
    const double w = 2.0 * 3.14159265358979;
    return 1.0 + amp / std::sqrt(1.5) *
                     (std::sin(w * t / 4.0 + phase[0]) + std::sin(w * t / 9.0 + phase[1]) +
                      std::sin(w * t / 2.3 + phase[2]));
  }
};

}  // namespace

kit::Result<SequencePlan> plan_sequence(const SequenceOptions& o, const replay::Dataset* sfly) {
  SequencePlan plan;
  if (!hal::kit::is_valid(o.camera)) return replay::ReadError{o.name, 0, "no camera to render with (SequenceOptions::camera)"};
  plan.camera = scaled_camera(o.camera, o.scale);
  const Eigen::Isometry3d T_BS = o.camera.T_BS;
  replay::Dataset& d = plan.dataset;
  d.format = replay::DatasetFormat::euroc;
  d.camera = calibration(plan.camera, o.rate_hz, T_BS);
  const int frames = o.frames > 0 ? o.frames : paper_frame_count(o.name) - o.first_frame;
  if (frames <= 0 || o.first_frame < 0) return replay::ReadError{o.name, 0, "unknown sequence name (DS1..DS4) and no frame count"};
  const TimeNs frame_period = hal::period_from_hz(o.rate_hz);

  std::mt19937_64 rng(o.seed * 0x9e3779b97f4a7c15ULL + 11);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> ph(0.0, 6.283185307179586);
  ExposureWander wander{o.exposure_wander, {ph(rng), ph(rng), ph(rng)}};
  const double blur_s = o.blur_ms * 1e-3;
  const int blur_n = o.blur_ms > 0.0 ? std::max(2, o.blur_samples) : 1;

  // T_WB at any time of the flight, for the exposure instants.
  std::function<std::optional<Eigen::Isometry3d>(TimeNs)> body_pose;
  TimeNs t0 = 0;

  if (o.name == "DS1") {
    if (sfly == nullptr || sfly->groundtruth.empty() || sfly->attitude.empty() || sfly->imu.empty()) {
      return replay::ReadError{"DS1", 0, "needs the sFly 1LoopDown log (IMU and Vicon)"};
    }
    t0 = sfly->groundtruth.front().t;
    const TimeNs span = sfly->groundtruth.back().t - t0;
    if (static_cast<TimeNs>(o.first_frame + frames - 1) * frame_period > span) {
      return replay::ReadError{"DS1", 0, "the log is shorter than the frames asked for"};
    }
    d.attitude = sfly->attitude;
    d.imu = sfly->imu;
    d.groundtruth = sfly->groundtruth;
    d.repairs = sfly->repairs;
    for (const auto& g : sfly->groundtruth) d.height.push_back({g.t, g.p.z() + 0.005 * unit(rng)});
    const auto* gt = &d.groundtruth;
    body_pose = [gt](TimeNs t) -> std::optional<Eigen::Isometry3d> {
      const auto p = replay::pose_at(*gt, t);
      if (!p) return std::nullopt;
      return T_WB_of(p->p, p->q);
    };
  } else {
    FlightSpec fs;
    fs.seed = o.seed;
    if (o.name == "DS2" || o.name == "DS3") {
      fs.shape = FlightShape::loops;
      fs.loops = o.name == "DS2" ? 2 : 3;
    } else if (o.name == "DS4") {
      fs.shape = FlightShape::hover;
    } else {
      return replay::ReadError{o.name, 0, "unknown sequence name (DS1..DS4)"};
    }
    // The flight spans the paper's frame count (so a short render is its start).
    const int full = paper_frame_count(o.name);
    fs.duration_s = static_cast<double>(full - 1) / o.rate_hz + 0.2;
    auto flight = std::make_shared<SyntheticFlight>(fs);
    OnboardErrorSpec es;
    es.seed = o.seed + 101;
    const OnboardErrors errors(es);
    t0 = 1'000 * kNsPerS;
    const TimeNs imu_period = 5 * kNsPerMs;  // 200 Hz, as the real log
    const TimeNs end = t0 + static_cast<TimeNs>(o.first_frame + frames - 1) * frame_period + 100 * kNsPerMs;
    for (TimeNs t = t0 + static_cast<TimeNs>(o.first_frame) * frame_period - 100 * kNsPerMs; t <= end; t += imu_period) {
      const double ts = to_seconds(t - t0) + 0.1;
      const FlightState s = flight->at(ts);
      const Eigen::Vector3d e = errors.attitude_error(ts);
      d.groundtruth.push_back({t, s.p, s.q()});
      d.attitude.push_back({t, kit::wrap_angle(s.roll + e[0]), kit::wrap_angle(s.pitch + e[1]),
                            kit::wrap_angle(s.yaw + e[2])});
      d.height.push_back({t, s.p.z() + es.height_noise_m * unit(rng)});
      replay::ImuSample imu;
      imu.t = t;
      for (int k = 0; k < 3; ++k) {
        imu.gyro[k] = es.gyro_scale * s.body_rate[k] + es.gyro_bias_rad_s + es.gyro_noise_rad_s * unit(rng);
        imu.accel[k] = s.specific_force[k] + es.accel_noise_m_s2 * unit(rng);
      }
      d.imu.push_back(imu);
    }
    body_pose = [flight, t0](TimeNs t) -> std::optional<Eigen::Isometry3d> {
      const FlightState s = flight->at(to_seconds(t - t0) + 0.1);
      return T_WB_of(s.p, s.q());
    };
  }

  for (int k = 0; k < frames; ++k) {
    const TimeNs t = t0 + static_cast<TimeNs>(o.first_frame + k) * frame_period;
    FramePlan fp;
    for (int i = 0; i < blur_n; ++i) {
      // Exposure centred on the timestamp.
      const double off = blur_n > 1 ? blur_s * (static_cast<double>(i) / (blur_n - 1) - 0.5) : 0.0;
      const TimeNs ti = t + hal::from_seconds(off);
      auto T = body_pose(ti);
      if (!T) T = body_pose(t);
      if (!T) return replay::ReadError{o.name, 0, "no pose at frame " + std::to_string(k)};
      fp.exposure.push_back(*T * T_BS);
    }
    fp.effects.gain = wander.at(to_seconds(t - t0));
    fp.effects.vignetting = o.vignetting;
    fp.effects.noise_sigma = o.noise_sigma;
    fp.effects.noise_seed = o.seed * 1'000'003ULL + static_cast<std::uint64_t>(o.first_frame + k);
    plan.frames.push_back(std::move(fp));
    d.frames.push_back({t, std::string{}});
  }
  return plan;
}

}  // namespace hal::sim::camera
