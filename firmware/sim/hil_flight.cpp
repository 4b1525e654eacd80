#include "firmware/sim/hil_flight.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <limits>
#include <optional>
#include <cmath>

#include "firmware/ground_link_inputs.hpp"
#include "firmware/ground_link/flight_commands.hpp"
#include "firmware/ground_link/ground_link.hpp"
#include "firmware/sim/sim_description.hpp"
#include "firmware/topology.hpp"
#include "hal/lockstep_schedule.hpp"
#include "hal/virtual_clock.hpp"

namespace firmware::sim {

namespace {
// One direction of an in-process datagram link: a fixed ring of datagrams (no allocation).
class DatagramQueue {
 public:
  bool push(const std::uint8_t* d, std::size_t n) noexcept {
    if (count_ == kSlots || n > kBytes) return false;
    Slot& s = slots_[(head_ + count_) % kSlots];
    std::copy(d, d + n, s.bytes.begin());
    s.n = n;
    ++count_;
    return true;
  }
  std::size_t pop(std::uint8_t* out, std::size_t capacity) noexcept {
    if (count_ == 0) return 0;
    const Slot& s = slots_[head_];
    const std::size_t n = std::min(s.n, capacity);
    std::copy(s.bytes.begin(), s.bytes.begin() + static_cast<std::ptrdiff_t>(n), out);
    head_ = (head_ + 1) % kSlots;
    --count_;
    return n;
  }
  bool empty() const noexcept { return count_ == 0; }
  void clear() noexcept { head_ = count_ = 0; }

 private:
  static constexpr std::size_t kSlots = 64, kBytes = drivers::mavlink::kMaxFrameBytes;
  struct Slot {
    std::array<std::uint8_t, kBytes> bytes{};
    std::size_t n = 0;
  };
  std::array<Slot, kSlots> slots_{};
  std::size_t head_ = 0, count_ = 0;
};

// The ground station's script with HilConfig::ground_commands, in order.
constexpr std::array<std::uint16_t, 3> kCommands{mav::kCmdComponentArmDisarm, mav::kCmdNavTakeoff,
                                                 mav::kCmdMissionStart};

// The vehicle's end of the pair.
class PairPort final : public hal::DatagramPort {
 public:
  PairPort(DatagramQueue& in, DatagramQueue& out) : in_(in), out_(out) {}
  hal::DatagramResult send(const std::uint8_t* data, std::size_t n) noexcept override {
    hal::DatagramResult r;
    if (!out_.push(data, n)) {
      r.error = hal::DatagramError::would_block;
      return r;
    }
    r.bytes = n;
    return r;
  }
  hal::DatagramResult receive(std::uint8_t* buffer, std::size_t capacity) noexcept override {
    hal::DatagramResult r;
    if (in_.empty()) {
      r.error = hal::DatagramError::would_block;
      return r;
    }
    r.bytes = in_.pop(buffer, capacity);
    return r;
  }
  bool has_peer() const noexcept override { return true; }
  hal::DatagramAddress peer() const noexcept override { return {0x7F000001, 14550}; }
  bool is_open() const noexcept override { return true; }

 private:
  DatagramQueue& in_;
  DatagramQueue& out_;
};
}  // namespace

hal::sim::world::SimWorldConfig world_config_for(const HilConfig& cfg) {
  hal::sim::world::SimWorldConfig w;
  w.seed = cfg.seed;
  w.wind = cfg.wind;
  w.start_x = cfg.start_x;
  w.start_y = cfg.start_y;
  w.start_yaw = cfg.start_yaw;
  w.scanner.model = simulated_urg(cfg.vehicle);
  w.autopilot.reads = simulated_arm7(cfg.vehicle.autopilot.scale);
  w.autopilot.baud = cfg.vehicle.autopilot.baud;
  const hal::replay::CameraCalibration cam = simulated_camera(cfg.vehicle);
  w.camera.intrinsics = cam;
  w.camera.T_BC = cam.T_BS;
  apply_battery(cfg.vehicle, w.vehicle.battery);
  w.faults = cfg.faults;
  return w;
}

bool truth_at(const HilResult& r, hal::TimeNs t, HilTruthSample& out) {
  const auto& k = r.truth_track;
  if (k.empty() || t < k.front().t || t > k.back().t) return false;
  const auto it = std::lower_bound(k.begin(), k.end(), t, [](const HilTruthSample& s, hal::TimeNs v) { return s.t < v; });
  if (it == k.begin() || it->t == t) {
    out = *it;
    out.t = t;
    return true;
  }
  const HilTruthSample& a = *(it - 1);
  const HilTruthSample& b = *it;
  const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  out = f < 0.5 ? a : b;
  out.t = t;
  out.position = a.position + f * (b.position - a.position);
  return true;
}

HilResult fly_hil(const control::Mission& mission, const HilConfig& cfg) {
  HilResult result;
  hal::VirtualClock clock(0);
  const hal::sim::world::SimWorldConfig wc = world_config_for(cfg);
  hal::sim::world::SimWorld world(wc, clock);

  TopologyOptions opt;
  opt.vehicle = cfg.vehicle;
  apply_vehicle(opt.vehicle, opt.executive);  // as the image does
  opt.camera = cfg.camera;
  opt.tracker = true;  // the world's tracker fixes arrive as the base station's would
  opt.executive.failsafe.fence.min = wc.vehicle.hold.min;
  opt.executive.failsafe.fence.max = wc.vehicle.hold.max;
  opt.initialise_at_start = true;
  opt.start_position = Eigen::Vector3d(cfg.start_x, cfg.start_y, 0.0);
  opt.start_yaw = cfg.start_yaw;
  opt.catalog_dir = cfg.catalog_dir;
  opt.mission_name = cfg.mission_name;
  opt.catalog_reserve_bytes = cfg.catalog_reserve_bytes;
  opt.capture_wall_clock = false;  // the simulation is deterministic: no UTC in its rows
  if (cfg.configure_fusion) {
    // As the topology makes it (the camera as configured, the tracker on), then the variant.
    estimation::fusion::FusionConfig f = flight_fusion_config(cfg.vehicle, cfg.camera);
    f.enabled[static_cast<std::size_t>(estimation::fusion::Source::tracker)] = opt.tracker;
    cfg.configure_fusion(f);
    opt.fusion = f;
  }
  Devices dev;
  dev.asctec = &world.asctec_port();
  dev.asctec_path = world.asctec_path();
  dev.urg = &world.urg_port();
  dev.urg_path = world.urg_path();
  if (cfg.camera) {
    dev.video = &world.camera_syscalls();
    dev.camera_path = world.camera_path();
  }
  Topology topo(clock, dev, opt);
  if (!topo.error().empty()) {
    result.start_error = topo.error();
    result.catalog_error = topo.error();
    return result;
  }
  result.catalog = topo.capture() != nullptr;
  if (const hal::kit::Status s = topo.flight().load(mission); !s) {
    result.start_error = s.error().message();
    return result;
  }

  hal::LockstepSchedule schedule(clock);
  schedule.set_observer(cfg.observer);
  if (result.catalog) {
    result.truth_track.reserve(static_cast<std::size_t>((cfg.warm_up_s + cfg.max_duration_s + 40.0) * 100.0));
  }
  schedule.add("world", hal::kNsPerMs, [&](const hal::Tick& t) {
    world.step(t.now);
    if (result.catalog && t.now % (10 * hal::kNsPerMs) == 0) {
      const hal::sim::TruthState& tr = world.vehicle().truth();
      result.truth_track.push_back({t.now, tr.position, tr.roll, tr.pitch, tr.yaw});
    }
    hal::sim::TrackerFix f;
    while (world.pop_tracker_fix(f)) topo.tracker_in().try_push({f.t, f.position, f.sigma});
  });
  topo.add_to(schedule);

  const hal::TimeNs t_start = hal::from_seconds(cfg.warm_up_s);
  // The base station (HilConfig::ground_link): its heartbeats through the vehicle's GroundLink.
  DatagramQueue to_vehicle, to_ground;
  PairPort vehicle_port(to_vehicle, to_ground);
  FlightControlCommands gcs_commands(topo.flight());
  std::optional<GroundLink> gcs;
  // ground_commands: the key both ends share, and a wall clock for the signing timestamps.
  drivers::mavlink::SigningKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(0x5A ^ (i * 7));
  constexpr std::int64_t kUnixBase = 1'760'000'000LL * hal::kNsPerS;  // a fixed date: the run stays deterministic
  if (cfg.ground_commands) {
    result.gcs_acks.reserve(64);
    result.landed_states.reserve(64);
    result.phases.reserve(64);
  }
  drivers::mavlink::MavlinkDecoder telemetry;  // the ground station's reader (ground_commands)
  telemetry.set_signing_key(key);
  if (cfg.ground_link) {
    GroundLinkConfig gc;
    gc.have_key = cfg.ground_commands;
    gc.key = key;
    gc.parameters = vehicle_parameters(cfg.vehicle);
    gc.have_reference = cfg.vehicle.reference.has_value();
    if (gc.have_reference) gc.reference = *cfg.vehicle.reference;
    gcs.emplace(gc, vehicle_port, gcs_commands, nullptr);  // the tracker's fixes come from the world here
    topo.flight().use_base_link();
    const hal::TimeNs cut = cfg.ground_link_cut_s < 0 ? -1 : t_start + hal::from_seconds(cfg.ground_link_cut_s);
    hal::TimeNs next_heartbeat = 20 * hal::kNsPerMs;
    std::uint8_t seq = 0;
    // ground_commands: the station's script (0 arm, 1 take-off, 2 mission start, 3 done) and what it reads.
    drivers::mavlink::Signer signer;
    signer.key = key;
    signer.link_id = 1;
    int script = 0;
    hal::TimeNs holding_since = -1;
    hal::TimeNs last_sent = -1;
    std::uint8_t landed = 0xFF;
    control::FlightPhase last_phase = control::FlightPhase::idle;
    schedule.add("ground", 20 * hal::kNsPerMs, [&, cut, next_heartbeat, seq, signer, script, holding_since, last_sent,
                                                landed, last_phase](const hal::Tick& t) mutable {
      if (cfg.ground_commands) {
        const FlightStatus& st = topo.flight().status();
        signer.advance_to(drivers::mavlink::signing_timestamp_from_unix_ns(kUnixBase + t.now));
        if (st.phase != last_phase) {
          last_phase = st.phase;
          result.phases.push_back(st.phase);
        }
        holding_since = st.phase == control::FlightPhase::holding ? (holding_since < 0 ? t.now : holding_since) : -1;
        // script: 0, 1, 2 the step whose command is due (when its condition holds), 10 + step waiting
        // for that command's COMMAND_ACK (sent again after 1 s without one), 3 done.
        const bool due = (script == 0 && t.now >= t_start) ||
                         (script == 1 && st.phase == control::FlightPhase::armed_idle) ||
                         (script == 2 && holding_since >= 0 &&
                          t.now - holding_since >= hal::from_seconds(cfg.ground_hold_s));
        const bool again = script >= 10 && t.now - last_sent > hal::kNsPerS;
        const bool paced = last_sent < 0 || t.now - last_sent > hal::kNsPerS;  // a refused one: once a second
        if ((due && paced) || again) {
          const int step = script >= 10 ? script - 10 : script;
          const std::uint16_t command = kCommands[static_cast<std::size_t>(step)];
          drivers::mavlink::CommandLong c;
          c.command = command;
          c.target_system = 1;
          c.target_component = 1;
          c.param1 = command == mav::kCmdComponentArmDisarm ? 1.0f : 0.0f;
          c.param7 = command == mav::kCmdNavTakeoff ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
          drivers::mavlink::FrameHeader h;
          h.seq = seq++;
          h.system_id = 255;
          h.component_id = 190;
          std::array<std::uint8_t, drivers::mavlink::kMaxFrameBytes> frame{};
          const std::size_t n = drivers::mavlink::encode(c, h, frame.data(), frame.size(), &signer);
          to_vehicle.push(frame.data(), n);
          last_sent = t.now;
          script = 10 + step;  // waiting for its acknowledgement
        }
      }
      if (t.now >= next_heartbeat && (cut < 0 || t.now < cut)) {
        drivers::mavlink::Heartbeat hb;
        hb.type = mav::kTypeGcs;
        hb.autopilot = 8;  // MAV_AUTOPILOT_INVALID
        drivers::mavlink::FrameHeader h;
        h.seq = seq++;
        h.system_id = 255;
        h.component_id = 190;
        std::array<std::uint8_t, drivers::mavlink::kMaxFrameBytes> frame{};
        const std::size_t n = drivers::mavlink::encode(hb, h, frame.data(), frame.size(), nullptr);
        to_vehicle.push(frame.data(), n);
        next_heartbeat += hal::kNsPerS;
      }
      const FlightStatus& st = topo.flight().status();
      if (CaptureLink* cap = topo.capture()) {
        payload::catalog::StoredCapture stored;
        while (cap->pop_stored(stored)) gcs->image_captured(captured_image(stored));
      }
      gcs->step(ground_link_inputs(st, topo.telemetry(), t.now, cfg.ground_commands ? kUnixBase + t.now : 0));
      if (gcs->last_gcs_heartbeat() != 0) topo.flight().base_heartbeat(gcs->last_gcs_heartbeat());
      if (!cfg.ground_commands) {
        to_ground.clear();  // the telemetry: nobody reads it here
        return;
      }
      // The station reads the acknowledgements and the landed state.
      std::array<std::uint8_t, drivers::mavlink::kMaxFrameBytes> buf{};
      for (std::size_t n = to_ground.pop(buf.data(), buf.size()); n > 0; n = to_ground.pop(buf.data(), buf.size())) {
        for (std::size_t k = 0; k <= n; ++k) {
          drivers::mavlink::MavlinkEvent e = k < n ? telemetry.feed(buf[k]) : telemetry.flush();
          for (; e != drivers::mavlink::MavlinkEvent::none; e = k < n ? telemetry.next() : telemetry.flush()) {
            if (e != drivers::mavlink::MavlinkEvent::frame) continue;
            const drivers::mavlink::Frame& f = telemetry.frame();
            drivers::mavlink::CommandAck ack;
            drivers::mavlink::ExtendedSysState x;
            if (drivers::mavlink::decode(f, ack)) {
              result.gcs_acks.push_back({ack.command, ack.result});
              const int waiting = script - 10;  // the step whose command this answers
              if (waiting >= 0 && waiting <= 2 && ack.command == kCommands[static_cast<std::size_t>(waiting)]) {
                // Accepted: the next step; refused: the same step again (paced).
                script = ack.result == mav::kResultAccepted ? waiting + 1 : waiting;
              }
            } else if (drivers::mavlink::decode(f, x) && x.landed_state != landed) {
              landed = x.landed_state;
              result.landed_states.push_back(landed);
            }
          }
        }
      }
    });
  }
  const hal::TimeNs t_end = t_start + hal::from_seconds(cfg.max_duration_s);
  result.start_ns = t_start;
  result.samples.reserve(static_cast<std::size_t>((cfg.max_duration_s + 40.0) * 10.0));
  bool requested = false;
  std::uint32_t refusals = 0;
  double disarmed_for = 0;
  double err_sq = 0;
  std::uint64_t err_n = 0;
  std::uint64_t operator_ticks = 0;
  const int n_waypoints = static_cast<int>(mission.waypoints.size());
  const auto wall_start = std::chrono::steady_clock::now();
  auto wall_since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  schedule.add("operator", 100 * hal::kNsPerMs, [&](const hal::Tick& t) {
    const FlightStatus& st = topo.flight().status();
    const hal::sim::TruthState& truth = world.vehicle().truth();
    if (cfg.progress && operator_ticks % 10 == 0) {
      HilProgress p;
      p.t = hal::to_seconds(t.now - t_start);
      p.wall_s = wall_since_start();
      p.sim_s = hal::to_seconds(t.now);
      p.phase = st.phase;
      p.waypoint = st.waypoint;
      p.waypoints = n_waypoints;
      p.truth = truth.position;
      cfg.progress(p);
    }
    ++operator_ticks;
    if (!requested && t.now >= t_start) {
      if (!cfg.ground_commands) topo.flight().request(FlightRequest::start);  // else the ground station arms
      requested = true;
      refusals = st.refusals;
      return;
    }
    if (!requested) return;
    if (st.refusals != refusals && st.refused == FlightRequest::start) {
      result.start_error = st.refusal.data();
      schedule.request_stop();
    }
    control::MissionEvent e;
    while (topo.flight().pop_event(e)) {
      if (e.kind == control::EventKind::waypoint_reached) ++result.waypoints_reached;
      if (e.kind == control::EventKind::capture_request) {
        ++result.captures;
        HilCapture c;
        c.t = hal::to_seconds(e.t - t_start);
        c.waypoint = e.waypoint;
        c.position = e.position;
        c.roll = e.roll;
        c.pitch = e.pitch;
        c.yaw = e.yaw;
        c.error = e.error;
        c.truth = truth.position;
        result.capture_list.push_back(c);
      }
      if (e.kind == control::EventKind::failsafe && result.first_failsafe == control::FailsafeAction::none) {
        result.first_failsafe = e.action;
        result.first_failsafe_reasons = e.reasons;
        result.first_failsafe_t = hal::to_seconds(e.t - t_start);
      }
      result.events.push_back(e);
    }
    result.max_height = std::max(result.max_height, truth.position.z());
    const estimation::fusion::FusedEstimate& fused = topo.telemetry();
    HilSample s;
    s.t = hal::to_seconds(t.now - t_start);
    s.truth = truth.position;
    s.estimate = Eigen::Vector3d(st.x, st.y, st.z);
    s.reference = Eigen::Vector3d(st.ref_x, st.ref_y, st.ref_z);
    s.truth_yaw = truth.yaw;
    s.estimate_yaw = fused.yaw;
    s.reference_yaw = st.ref_yaw;
    s.phase = st.phase;
    s.waypoint = st.waypoint;
    s.position_valid = st.position_valid;
    s.height_valid = fused.height_valid;
    s.position_sigma = fused.position_sigma;
    s.on_ground = truth.on_ground;
    s.battery_voltage = world.vehicle().battery_voltage();
    s.battery_charge = world.vehicle().state_of_charge();
    for (int i = 0; i < estimation::fusion::kSourceCount; ++i) {
      const auto& src = fused.sources[static_cast<std::size_t>(i)];
      const std::uint8_t bit = hil_source_bit(static_cast<estimation::fusion::Source>(i));
      if (src.enabled) s.sources_enabled |= bit;
      if (src.active) s.sources_active |= bit;
      s.out_reason[static_cast<std::size_t>(i)] = src.reason;
    }
    result.samples.push_back(s);
    if (!truth.on_ground) {
      if (st.position_valid) {
        err_sq += (s.estimate - s.truth).head<2>().squaredNorm();
        ++err_n;
        result.valid_airborne_s += 0.1;
      } else {
        result.invalid_airborne_s += 0.1;
      }
    }
    disarmed_for = st.phase == control::FlightPhase::disarmed ? disarmed_for + 0.1 : 0;
    const bool at_rest = truth.on_ground && !truth.motors_on;
    if ((disarmed_for > 1.5 && at_rest) || disarmed_for > 30 || t.now >= t_end) schedule.request_stop();
  });
  schedule.run_until(t_end + hal::kNsPerS);
  topo.stop_capture();  // every queued capture written before the counters are read
  if (topo.capture() != nullptr) {
    result.capture = topo.capture()->counters();
    result.capture_status = topo.capture()->status_line();
  }
  result.wall_s = wall_since_start();
  result.realtime_factor = result.wall_s > 0 ? hal::to_seconds(clock.now()) / result.wall_s : 0;
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    const hal::LatencyHistogram& h = schedule.wall_time(i);
    StepTiming st;
    st.name = schedule.name(i);
    st.runs = h.count();
    st.mean_us = static_cast<double>(h.mean()) / 1e3;
    st.p50_us = static_cast<double>(h.percentile(0.5)) / 1e3;
    st.p99_us = static_cast<double>(h.percentile(0.99)) / 1e3;
    st.max_us = static_cast<double>(h.max()) / 1e3;
    result.timing.push_back(st);
  }

  const hal::sim::SimulatedVehicle& vehicle = world.vehicle();
  const hal::sim::TruthState& truth = vehicle.truth();
  result.final_phase = topo.flight().executive().phase();
  result.latched = topo.flight().executive().latched_failsafe();
  result.reached_end = result.final_phase == control::FlightPhase::disarmed;
  result.landed = truth.on_ground && !truth.motors_on;
  result.wall_collisions = vehicle.wall_collision_count();
  result.max_floor_impact = vehicle.max_floor_impact_speed();
  const int n_coll = std::min(vehicle.collision_count(), hal::sim::SimulatedVehicle::kMaxCollisions);
  for (int i = 0; i < n_coll; ++i) {
    result.collisions.push_back(vehicle.collision(i));
    if (vehicle.collision(i).surface == hal::sim::Surface::floor) ++result.floor_collisions;
  }
  result.duration_s = hal::to_seconds(clock.now() - t_start);
  result.commander = topo.flight().commander().counters();
  result.estimate_error_xy_rms = err_n ? std::sqrt(err_sq / static_cast<double>(err_n)) : 0;
  if (topo.camera_worker() != nullptr) result.frames_processed = topo.camera_worker()->counters().processed;
  if (gcs) {
    result.gcs_heartbeats = gcs->counters().gcs_heartbeats;
    result.link_losses = gcs->counters().link_losses;
    result.captures_reported = gcs->counters().captures_reported;
  }
  return result;
}

}  // namespace firmware::sim
