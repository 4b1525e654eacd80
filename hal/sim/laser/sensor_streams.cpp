#include "hal/sim/laser/sensor_streams.hpp"

#include <algorithm>
#include <cmath>

#include "hal/kit/random.hpp"
#include "hal/replay/interpolation.hpp"

namespace hal::sim::laser {
namespace {

using kit::stream_seed;  // independent generators per stream and seed

Eigen::Isometry3d pose(const replay::PoseSample& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = p.q.normalized().toRotationMatrix();
  T.translation() = p.p;
  return T;
}

}  // namespace

std::vector<replay::TrackerFix> render_tracker(const std::vector<replay::PoseSample>& gt, TimeNs t0, TimeNs t1,
                                               const TrackerSpec& spec, std::uint64_t seed, TrackerStats* stats) {
  kit::Random rng(stream_seed(seed, 2));
  TrackerStats st;
  std::vector<replay::TrackerFix> out;
  const TimeNs period = period_from_hz(spec.rate_hz);
  const double dt = 1.0 / spec.rate_hz;
  const double p_occlusion = spec.occlusions_per_minute / 60.0 * dt;
  TimeNs occluded_until = -1;
  TimeNs last_arrival = 0;
  double latency_sum = 0.0;
  for (TimeNs t = t0; t <= t1; t += period) {
    // Every draw happens for every tick, so a change of one probability does not reshuffle the rest.
    const double occ_draw = rng.uniform(), occ_len = rng.uniform(), loss_draw = rng.uniform(), lat_draw = rng.uniform();
    Eigen::Vector3d n;
    for (int i = 0; i < 3; ++i) n[i] = rng.normal();  // in order: arguments' order is unspecified
    if (t >= occluded_until && occ_draw < p_occlusion) {
      ++st.occlusions;
      occluded_until = t + from_seconds(spec.occlusion_min_s + occ_len * (spec.occlusion_max_s - spec.occlusion_min_s));
    }
    if (t < occluded_until) {
      ++st.occluded_fixes;
      continue;
    }
    if (loss_draw < spec.packet_loss) {
      ++st.lost_packets;
      continue;
    }
    const auto p = replay::pose_at(gt, t);
    if (!p) continue;
    const double latency = spec.latency_min_s + lat_draw * (spec.latency_max_s - spec.latency_min_s);
    const TimeNs arrival = std::max(t + from_seconds(latency), last_arrival);
    last_arrival = arrival;
    latency_sum += to_seconds(arrival - t);
    out.push_back({t, arrival, p->p + spec.sigma * n, spec.sigma});
  }
  st.fixes = static_cast<int>(out.size());
  st.mean_latency_s = out.empty() ? 0.0 : latency_sum / static_cast<double>(out.size());
  if (stats != nullptr) *stats = st;
  return out;
}

std::vector<replay::BaroSample> render_baro(const std::vector<replay::PoseSample>& gt, TimeNs t0, TimeNs t1,
                                            const BaroSpec& spec, std::uint64_t seed, BaroStats* stats) {
  kit::Random rng(stream_seed(seed, 3));
  BaroStats st;
  st.zero_offset = rng.uniform(-spec.zero_range, spec.zero_range);
  const TimeNs period = period_from_hz(spec.rate_hz);
  const double walk = spec.drift * std::sqrt(1.0 / spec.rate_hz / 60.0);  // per step
  double bias = 0.0;
  std::vector<replay::BaroSample> out;
  for (TimeNs t = t0; t <= t1; t += period) {
    bias += walk * rng.normal();
    const double noise = spec.noise * rng.normal();
    const auto p = replay::pose_at(gt, t);
    if (!p) continue;
    st.max_abs_bias = std::max(st.max_abs_bias, std::abs(bias));
    out.push_back({t, p->p.z() + st.zero_offset + bias + noise});
  }
  st.final_bias = bias;
  st.samples = static_cast<int>(out.size());
  if (stats != nullptr) *stats = st;
  return out;
}

kit::Result<SensorStreamsReport> add_sensor_streams(replay::Dataset& d, const SensorStreamsSpec& spec) {
  if (d.groundtruth.size() < 2) return replay::ReadError{"groundtruth", 0, "the sensor streams need ground truth"};
  TimeNs t0 = d.groundtruth.front().t, t1 = d.groundtruth.back().t;
  if (!d.frames.empty()) {
    t0 = std::max(t0, d.frames.front().t);
    t1 = std::min(t1, d.frames.back().t);
  }
  if (t1 <= t0) return replay::ReadError{"groundtruth", 0, "the ground truth does not cover the frames"};
  SensorStreamsReport rep;

  std::vector<Eigen::Vector3d> path;
  for (const auto& g : d.groundtruth) {
    if (g.t >= t0 && g.t <= t1) path.push_back(g.p);
  }
  HoldSpec hs = spec.hold;
  hs.seed = stream_seed(spec.seed, 1);
  rep.hold = make_hold(hs, path);

  if (spec.scans) {
    if (spec.urg.calibration.beams <= 0) return replay::ReadError{"scan0", 0, "no scanner to simulate (SensorStreamsSpec::urg)"};
    ScannerModel model = spec.urg;
    model.noise = spec.scanner;
    const LaserScanner scanner(model);
    d.laser = model.calibration;
    d.scans.clear();
    const TimeNs period = period_from_hz(model.calibration.rate_hz);
    long long returns = 0, measured = 0;
    std::uint64_t k = 0;
    for (TimeNs t = t0 + from_seconds(spec.scan_phase_s); t <= t1; t += period, ++k) {
      const auto p = replay::pose_at(d.groundtruth, t);
      if (!p) continue;
      replay::ScanRecord s = scanner.scan(rep.hold, t, pose(*p), stream_seed(spec.seed, 1000 + k));
      for (int i = model.first_measured; i <= model.last_measured; ++i) {
        const bool ok = std::isfinite(s.ranges[static_cast<std::size_t>(i)]);
        returns += ok ? 1 : 0;
        ++measured;
        for (int m = 0; m < model.calibration.mirror_count; ++m) {
          const auto& b = model.calibration.mirror[m];
          if (ok && i >= b.first_beam && i <= b.last_beam) ++rep.mirror_readings;
        }
      }
      d.scans.push_back(std::move(s));
    }
    rep.scans = static_cast<int>(d.scans.size());
    rep.measured_fraction = measured > 0 ? static_cast<double>(returns) / static_cast<double>(measured) : 0.0;
  }
  if (spec.tracker) d.tracker = render_tracker(d.groundtruth, t0, t1, spec.tracker_spec, spec.seed, &rep.tracker);
  if (spec.baro) d.baro = render_baro(d.groundtruth, t0, t1, spec.baro_spec, spec.seed, &rep.baro);
  return rep;
}

}  // namespace hal::sim::laser
