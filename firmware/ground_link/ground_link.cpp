#include "firmware/ground_link/ground_link.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>

#include <Eigen/Geometry>

namespace firmware {

namespace ml = drivers::mavlink;

const char* to_string(GroundCommand c) noexcept {
  switch (c) {
    case GroundCommand::arm: return "arm";
    case GroundCommand::disarm: return "disarm";
    case GroundCommand::take_off: return "take-off";
    case GroundCommand::land: return "land";
    case GroundCommand::hold: return "hold";
    case GroundCommand::resume: return "resume";
    case GroundCommand::mission_start: return "mission start";
  }
  return "?";
}

namespace {

hal::TimeNs period_of(double hz) noexcept {
  return hz > 0 ? static_cast<hal::TimeNs>(static_cast<double>(hal::kNsPerS) / hz) : 0;
}

std::uint8_t system_status_of(control::FlightPhase p) noexcept {
  using P = control::FlightPhase;
  switch (p) {
    case P::idle:
    case P::disarmed: return mav::kStateStandby;
    case P::failsafe_hold:
    case P::failsafe_land: return mav::kStateCritical;
    case P::descend_blind: return mav::kStateEmergency;
    default: return mav::kStateActive;
  }
}

std::uint8_t landed_state_of(control::FlightPhase p) noexcept {
  using P = control::FlightPhase;
  switch (p) {
    case P::idle:
    case P::arming:
    case P::armed_idle:
    case P::disarmed: return mav::kLandedOnGround;
    case P::taking_off: return mav::kLandedTakeoff;
    case P::landing:
    case P::failsafe_land:
    case P::descend_blind: return mav::kLandedLanding;
    default: return mav::kLandedInAir;
  }
}

std::uint8_t base_mode_of(const GroundLinkInputs& in) noexcept {
  std::uint8_t m = mav::kModeFlagCustomModeEnabled;
  if (in.armed) m |= mav::kModeFlagSafetyArmed | mav::kModeFlagGuidedEnabled | mav::kModeFlagAutoEnabled;
  if (in.phase == control::FlightPhase::pilot_control) m |= mav::kModeFlagManualInputEnabled;
  return m;
}

std::uint16_t saturate_u16(std::uint64_t v) noexcept {
  return v > 0xFFFF ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(v);
}

// SYS_STATUS's and BATTERY_STATUS's voltage [mV] (UINT16_MAX: unknown) and charge [%] (-1: unknown).
std::uint16_t battery_millivolts(const GroundLinkInputs& in) noexcept {
  return in.battery_v > 0 ? saturate_u16(static_cast<std::uint64_t>(in.battery_v * 1000.0 + 0.5)) : 0xFFFF;
}
std::int8_t battery_remaining_of(const GroundLinkInputs& in) noexcept {
  const bool known = in.battery_remaining_pct >= 0 && in.battery_remaining_pct <= 100;
  return static_cast<std::int8_t>(known ? in.battery_remaining_pct : -1);
}

}  // namespace

GroundLink::GroundLink(const GroundLinkConfig& config, hal::DatagramPort& port, CommandSink& commands,
                       hal::SpscRing<estimation::fusion::TrackerInput>* tracker)
    : cfg_(config), port_(port), commands_(commands), tracker_(tracker) {
  // The mission storage, sized once: nothing in step() allocates.
  limits_ = commands_.mission_limits();
  const std::size_t items = std::min<std::size_t>(cfg_.max_mission_items, 0xFFFF);
  active_.resize(items);
  staging_.resize(items);
  active_wp_item_.resize(limits_.max_waypoints);
  staging_wp_item_.resize(limits_.max_waypoints);
  staging_mission_.waypoints.reserve(limits_.max_waypoints);
  if (cfg_.have_key) decoder_.set_signing_key(cfg_.key);
  signer_.key = cfg_.key;
  signer_.link_id = cfg_.link_id;
  const GroundLinkRates& r = cfg_.rates;
  // The parameters: the vehicle's, then a rate per stream (in StreamId's order).
  params_.reserve(cfg_.parameters.size() + kStreamCount);
  params_ = cfg_.parameters;
  first_rate_param_ = params_.size();
  const std::array<std::pair<const char*, double>, kStreamCount> rates{{
      {"SR_HEARTBEAT", r.heartbeat}, {"SR_SYS_STATUS", r.sys_status}, {"SR_BATTERY", r.battery_status},
      {"SR_ATTITUDE", r.attitude}, {"SR_LOCAL_POS", r.local_position}, {"SR_EXT_STATE", r.extended_sys_state},
      {"SR_MIS_CURRENT", r.mission_current}, {"SR_ORIGIN", r.origin}, {"SR_TIMESYNC", r.timesync},
      {"SR_ESTIMATOR", r.estimator_status}}};
  for (const auto& [name, hz] : rates) {
    LinkParameter p = link_parameter(name, hz);
    p.read_only = false;
    p.min = 0.0f;
    p.max = kMaxStreamRate;
    params_.push_back(p);
  }
  // Without heartbeats a ground station loses the vehicle: that one stays on.
  params_[first_rate_param_ + kHeartbeat].min = 0.5f;
  param_period_ = period_of(cfg_.param_rate > 0 ? cfg_.param_rate : 40.0);
  // Each stream's period from its rate (the configured double here; a PARAM_SET's value later): one rule.
  for (std::size_t id = 0; id < kStreamCount; ++id) set_stream_period(id, rates[id].second);
}

void GroundLink::set_stream_period(std::size_t id, double hz) noexcept {
  // GPS_GLOBAL_ORIGIN and HOME_POSITION need a reference point, whatever their rate.
  streams_[id].period = id == kOrigin && !cfg_.have_reference ? 0 : period_of(hz);
}

void GroundLink::apply_stream_rate(std::size_t index, const GroundLinkInputs& in) noexcept {
  const std::size_t id = index - first_rate_param_;
  set_stream_period(id, params_[index].value);
  streams_[id].next = in.now;  // the new rate starts now
}

bool GroundLink::queue_statustext(std::uint8_t severity, const char* text) noexcept {
  if (text_count_ == kTextQueue) {
    ++c_.statustexts_dropped;
    return false;
  }
  Text& t = texts_[(text_head_ + text_count_) % kTextQueue];
  t.severity = severity;
  t.text.fill('\0');
  for (std::size_t i = 0; i < t.text.size() && text[i] != '\0'; ++i) t.text[i] = text[i];
  t.id = 0;
  t.chunk_seq = 0;
  ++text_count_;
  return true;
}

bool GroundLink::queue_statustext_long(std::uint8_t severity, const char* text) noexcept {
  const std::size_t n = std::strlen(text);
  if (n <= 50) return queue_statustext(severity, text);
  const std::size_t chunks = n / 50 + 1;  // the last one carries the NUL (empty when n is a multiple of 50)
  if (text_count_ + chunks > kTextQueue) {
    ++c_.statustexts_dropped;
    return false;
  }
  ++text_id_;
  if (text_id_ == 0) text_id_ = 1;  // 0: not chunked
  for (std::size_t k = 0; k < chunks; ++k) {
    Text& t = texts_[(text_head_ + text_count_) % kTextQueue];
    t.severity = severity;
    t.text.fill('\0');
    for (std::size_t i = 0; i < t.text.size() && k * 50 + i < n; ++i) t.text[i] = text[k * 50 + i];
    t.id = text_id_;
    t.chunk_seq = static_cast<std::uint8_t>(k);
    ++text_count_;
  }
  return true;
}

template <class M>
void GroundLink::send(const M& m) noexcept {
  ml::FrameHeader h;
  h.seq = seq_;
  h.system_id = cfg_.system_id;
  h.component_id = cfg_.component_id;
  const bool sign = cfg_.have_key && cfg_.sign_outgoing;
  const std::size_t n = ml::encode(m, h, tx_.data(), tx_.size(), sign ? &signer_ : nullptr);
  ++seq_;  // a frame the port then drops still used its sequence number: the receiver sees the loss
  const hal::DatagramResult r = port_.send(tx_.data(), n);
  if (!r.ok()) {
    ++c_.send_failures;
    return;
  }
  ++c_.frames_out;
  c_.bytes_out += n;
}

void GroundLink::step(const GroundLinkInputs& in) noexcept {
  if (boot_ < 0) boot_ = in.now;
  if (in.unix_ns > 0) {
    const std::uint64_t ts = ml::signing_timestamp_from_unix_ns(in.unix_ns);
    decoder_.set_time(ts);
    signer_.advance_to(ts);
  }
  now_ = in.now;
  receive(in);
  poll_command(in.now);
  // The link: alive while GCS heartbeats keep coming.
  const bool alive = last_gcs_heartbeat_ != 0 && in.now - last_gcs_heartbeat_ <= cfg_.link_timeout;
  if (link_alive_ && !alive) ++c_.link_losses;
  link_alive_ = alive;
  watch_flight(in);
  watch_sources(in);
  mission_step(in);
  param_step(in);
  send_captures();
  while (text_count_ > 0) {
    ml::Statustext s;
    s.severity = texts_[text_head_].severity;
    s.text = texts_[text_head_].text;
    s.id = texts_[text_head_].id;
    s.chunk_seq = texts_[text_head_].chunk_seq;
    send(s);
    ++c_.statustexts;
    text_head_ = (text_head_ + 1) % kTextQueue;
    --text_count_;
  }
  send_streams(in);
}

namespace {
// The system id in the header of the frame a datagram starts with (v2: byte
// 5, v1: byte 3), or GroundLink::kUnframedSender. Unverified: for budgets only.
std::size_t sender_of(const std::uint8_t* d, std::size_t n) noexcept {
  if (n >= ml::kHeaderV2 && d[0] == ml::kStxV2) return d[5];
  if (n >= ml::kHeaderV1 && d[0] == ml::kStxV1) return d[3];
  return GroundLink::kUnframedSender;
}
}  // namespace

void GroundLink::receive(const GroundLinkInputs& in) noexcept {
  sender_datagrams_.fill(0);
  int decoded = 0;
  for (int i = 0; i < cfg_.max_datagrams_per_step; ++i) {
    const hal::DatagramResult r = port_.receive(rx_.data(), rx_.size());
    if (r.error == hal::DatagramError::would_block) break;
    if (!r.ok()) {
      ++c_.receive_failures;
      continue;
    }
    ++c_.datagrams_in;
    c_.bytes_in += r.bytes;
    if (cfg_.datagram_boundaries) {
      const std::size_t sender = sender_of(rx_.data(), r.bytes);
      if (sender_datagrams_[sender] >= cfg_.max_datagrams_per_sender_per_step) {
        ++c_.datagrams_rate_limited;
        ++rate_limited_[sender];
        continue;
      }
      ++sender_datagrams_[sender];
    }
    if (decoded >= cfg_.max_decoded_per_step) {
      ++c_.datagrams_over_budget;
      continue;
    }
    ++decoded;
    for (std::size_t k = 0; k < r.bytes; ++k) {
      for (ml::MavlinkEvent e = decoder_.feed(rx_[k]); e != ml::MavlinkEvent::none; e = decoder_.next()) handle_event(e, in);
    }
    if (cfg_.datagram_boundaries) {
      for (ml::MavlinkEvent e = decoder_.flush(); e != ml::MavlinkEvent::none; e = decoder_.flush()) handle_event(e, in);
    }
  }
}

void GroundLink::handle_event(ml::MavlinkEvent e, const GroundLinkInputs& in) noexcept {
  switch (e) {
    case ml::MavlinkEvent::frame:
      ++c_.frames_in;
      handle_frame(decoder_.frame(), in);
      break;
    case ml::MavlinkEvent::rejected:
      // A whole frame whose signature failed: only commands and mission changes get an answer.
      switch (decoder_.frame().msgid) {
        case ml::CommandLong::kId:
        case ml::CommandInt::kId: handle_command(decoder_.frame(), true, decoder_.last_error()); break;
        case ml::MissionCount::kId:
        case ml::MissionItemInt::kId:
        case ml::MissionClearAll::kId:
        case ml::MissionSetCurrent::kId: handle_mission(decoder_.frame(), true, decoder_.last_error(), in); break;
        case ml::ParamSet::kId: handle_param(decoder_.frame(), true, decoder_.last_error(), in); break;
        case ml::VisionPositionEstimate::kId:
        case ml::AttPosMocap::kId:
          ++c_.fixes_bad_signature;
          report_fix_denial(ml::to_string(decoder_.last_error()));
          break;
        case ml::Timesync::kId: ++c_.timesync_bad_signature; break;  // never moves a clock offset
        default: break;
      }
      break;
    case ml::MavlinkEvent::error: ++c_.decode_errors; break;
    case ml::MavlinkEvent::none: break;
  }
}

void GroundLink::handle_frame(const ml::Frame& f, const GroundLinkInputs& in) noexcept {
  switch (f.msgid) {
    case ml::Heartbeat::kId: {
      ml::Heartbeat hb;
      ml::decode(f, hb);
      if (hb.type != mav::kTypeGcs) return;
      ++c_.gcs_heartbeats;
      last_gcs_heartbeat_ = in.now;
      return;
    }
    case ml::VisionPositionEstimate::kId: {
      if (!fix_signed(f)) return;
      ml::VisionPositionEstimate v;
      ml::decode(f, v);
      handle_fix(f.system_id, static_cast<hal::TimeNs>(v.usec) * 1000, v.x, v.y, v.z, v.covariance.data(), in);
      return;
    }
    case ml::AttPosMocap::kId: {
      if (!fix_signed(f)) return;
      ml::AttPosMocap m;
      ml::decode(f, m);
      handle_fix(f.system_id, static_cast<hal::TimeNs>(m.time_usec) * 1000, m.x, m.y, m.z, m.covariance.data(), in);
      return;
    }
    case ml::CommandLong::kId:
    case ml::CommandInt::kId: handle_command(f, false, ml::MavlinkError::none); return;
    case ml::MissionCount::kId:
    case ml::MissionItemInt::kId:
    case ml::MissionClearAll::kId:
    case ml::MissionSetCurrent::kId:
    case ml::MissionRequestList::kId:
    case ml::MissionRequestInt::kId:
    case ml::MissionAck::kId: handle_mission(f, false, ml::MavlinkError::none, in); return;
    case ml::Timesync::kId: handle_timesync(f, in); return;
    case ml::ParamRequestList::kId:
    case ml::ParamRequestRead::kId:
    case ml::ParamSet::kId: handle_param(f, false, ml::MavlinkError::none, in); return;
    default: return;
  }
}

bool GroundLink::fix_signed(const ml::Frame& f) noexcept {
  if (!cfg_.have_key || f.auth == ml::Auth::verified) return true;
  ++c_.fixes_unsigned;
  report_fix_denial("unsigned");
  return false;
}

void GroundLink::report_fix_denial(const char* why) noexcept {
  if (now_ < fix_denial_next_) return;
  fix_denial_next_ = now_ + cfg_.fix_denial_report;
  char text[51];
  std::snprintf(text, sizeof text, "tracker fix denied: %s (%llu in all)", why,
                static_cast<unsigned long long>(c_.fixes_unsigned + c_.fixes_bad_signature));
  queue_statustext(mav::kSeverityWarning, text);
}

void GroundLink::handle_fix(std::uint8_t sender, hal::TimeNs t_remote, double n, double e, double d, const float* cov,
                            const GroundLinkInputs& in) noexcept {
  ++c_.fixes;
  if (!std::isfinite(n) || !std::isfinite(e) || !std::isfinite(d)) {
    ++c_.fixes_not_finite;
    return;
  }
  estimation::fusion::TrackerInput fix;
  hal::TimeNs offset = cfg_.remote_time_offset;
  for (const ClockOffset& o : offsets_) {
    if (o.valid && o.system == sender) offset = o.offset;
  }
  fix.t = t_remote + offset;
  if (fix.t > in.now + cfg_.max_fix_lead) {
    ++c_.fixes_future;
    return;
  }
  if (in.now - fix.t > cfg_.max_fix_age) {
    ++c_.fixes_stale;
    return;
  }
  double x = 0, y = 0, z = 0;
  from_ned(n, e, d, x, y, z);
  fix.p = Eigen::Vector3d(x, y, z);
  // The covariance's upper triangle (row-major, 6x6: x, y, z, then the angles):
  // its first element NaN means "unknown" (common.xml); an absent extension reads as zero.
  fix.sigma = cfg_.default_fix_sigma;
  const double vxx = cov[0], vyy = cov[6], vzz = cov[11];
  if (std::isfinite(vxx) && std::isfinite(vyy) && std::isfinite(vzz) && vxx > 0 && vyy > 0 && vzz > 0) {
    fix.sigma = std::sqrt(std::max(vxx, std::max(vyy, vzz)));
  }
  if (tracker_ == nullptr || !tracker_->try_push(fix)) ++c_.fixes_dropped_ring_full;
}

void GroundLink::handle_command(const ml::Frame& f, bool rejected, ml::MavlinkError why) noexcept {
  // COMMAND_LONG and COMMAND_INT carry the same commands here: of
  // COMMAND_INT's position only z is used (a take-off's height, param7's
  // place), and both are answered alike.
  struct {
    std::uint16_t command = 0;
    float param1 = 0, param2 = 0, param7 = 0;
    std::uint8_t target_system = 0;
  } cmd;
  if (f.msgid == ml::CommandInt::kId) {
    ml::CommandInt m;
    ml::unpack(f.payload.data(), m);
    cmd = {m.command, m.param1, m.param2, m.z, m.target_system};
  } else {
    ml::CommandLong m;
    ml::unpack(f.payload.data(), m);
    cmd = {m.command, m.param1, m.param2, m.param7, m.target_system};
  }
  if (cmd.target_system != 0 && cmd.target_system != cfg_.system_id) {
    ++c_.commands_not_for_us;  // another vehicle's: not ours to answer
    return;
  }
  ++c_.commands;
  ml::CommandAck ack;
  ack.command = cmd.command;
  ack.target_system = f.system_id;
  ack.target_component = f.component_id;
  char text[51];
  const char* reason = nullptr;
  const Deny deny = authorise(f, rejected, why);
  switch (deny) {
    case Deny::none: break;
    case Deny::no_key: ++c_.commands_other_rejection; reason = "no vehicle key"; break;
    case Deny::not_signed: ++c_.commands_unsigned; reason = "unsigned"; break;
    case Deny::bad_signature: ++c_.commands_bad_signature; reason = ml::to_string(why); break;
    case Deny::replayed: ++c_.commands_replayed; reason = ml::to_string(why); break;
    case Deny::stale: ++c_.commands_stale; reason = ml::to_string(why); break;
    default: ++c_.commands_other_rejection; reason = ml::to_string(why); break;  // kOther (authorise() gives no flight refusals)
  }
  if (reason != nullptr) {
    ack.result = mav::kResultDenied;
    ack.result_param2 = static_cast<std::int32_t>(deny);
    send(ack);
    std::snprintf(text, sizeof text, "cmd %u denied: %s", static_cast<unsigned>(cmd.command), reason);
    queue_statustext(mav::kSeverityWarning, text);
    return;
  }
  if (cmd.command == mav::kCmdRevisitImage) {  // the mission protocol's side: ground_link_mission.cpp
    handle_revisit(f, cmd.param1, cmd.param2);
    return;
  }
  bool known = true;
  GroundCommand gc = GroundCommand::land;
  CommandArgs args;
  switch (cmd.command) {
    case mav::kCmdComponentArmDisarm:
      if (cmd.param1 == 1.0f) gc = GroundCommand::arm;
      else if (cmd.param1 == 0.0f) gc = GroundCommand::disarm;
      else known = false;
      args.force = cmd.param2 == kForceArmDisarm;
      break;
    case mav::kCmdNavTakeoff:
      gc = GroundCommand::take_off;
      args.takeoff_height = static_cast<double>(cmd.param7);  // NaN: the default height
      break;
    case mav::kCmdNavLand: gc = GroundCommand::land; break;
    case mav::kCmdDoPauseContinue:
      if (cmd.param1 == 0.0f) gc = GroundCommand::hold;
      else if (cmd.param1 == 1.0f) gc = GroundCommand::resume;
      else known = false;
      break;
    case mav::kCmdMissionStart: gc = GroundCommand::mission_start; break;
    default: known = false; break;
  }
  if (!known) {
    ++c_.commands_unsupported;
    ack.result = mav::kResultUnsupported;
    send(ack);
    std::snprintf(text, sizeof text, "cmd %u unsupported", static_cast<unsigned>(cmd.command));
    queue_statustext(mav::kSeverityWarning, text);
    return;
  }
  if (pending_.active) {  // one command at a time waits for the flight's answer
    ++c_.commands_busy;
    ack.result = mav::kResultTemporarilyRejected;
    std::snprintf(text, sizeof text, "%s: busy with cmd %u, try again", to_string(gc),
                  static_cast<unsigned>(pending_.command));
    queue_statustext(mav::kSeverityInfo, text);
    send(ack);
    return;
  }
  switch (commands_.submit(gc, args)) {
    case CommandOutcome::pending:
      pending_ = {true, cmd.command, f.system_id, f.component_id, gc, now_ + cfg_.command_answer_timeout};
      return;  // the COMMAND_ACK waits for the flight's answer (poll_command)
    case CommandOutcome::accepted:
      ++c_.commands_accepted;
      ack.result = mav::kResultAccepted;
      break;
    case CommandOutcome::refused:
      ++c_.commands_refused;
      ack.result = mav::kResultDenied;
      ack.result_param2 = static_cast<std::int32_t>(CommandDenial::other);
      break;
    case CommandOutcome::unsupported:
      ++c_.commands_unsupported;
      ack.result = mav::kResultUnsupported;
      std::snprintf(text, sizeof text, "%s: unsupported", to_string(gc));
      queue_statustext(mav::kSeverityWarning, text);
      break;
    case CommandOutcome::busy:
      ++c_.commands_busy;
      ack.result = mav::kResultTemporarilyRejected;
      std::snprintf(text, sizeof text, "%s: busy, try again", to_string(gc));
      queue_statustext(mav::kSeverityInfo, text);
      break;
  }
  send(ack);
}

void GroundLink::poll_command(hal::TimeNs now) noexcept {
  if (!pending_.active) return;
  const CommandAnswer a = commands_.poll();
  ml::CommandAck ack;
  ack.command = pending_.command;
  ack.target_system = pending_.sys;
  ack.target_component = pending_.comp;
  if (a.outcome == CommandOutcome::accepted) {
    ++c_.commands_accepted;
    ack.result = mav::kResultAccepted;
  } else if (a.outcome == CommandOutcome::pending) {
    if (now < pending_.deadline) return;
    ++c_.commands_unanswered;
    ack.result = mav::kResultFailed;
    ack.result_param2 = static_cast<std::int32_t>(CommandDenial::no_answer);
    char text[51];
    std::snprintf(text, sizeof text, "%s: no answer from the flight", to_string(pending_.gc));
    queue_statustext(mav::kSeverityError, text);
  } else {
    // The flight refused it; its STATUSTEXT `refused: <why>` follows from its status.
    ++c_.commands_refused;
    const bool later = a.why == CommandDenial::preflight || a.why == CommandDenial::not_now;
    ack.result = later ? mav::kResultTemporarilyRejected : mav::kResultDenied;
    ack.result_param2 = static_cast<std::int32_t>(a.why);
  }
  pending_.active = false;
  send(ack);
}

bool GroundLink::image_captured(const CapturedImage& c) noexcept {
  if (captured_count_ == captured_.size()) {
    ++c_.captures_dropped;
    return false;
  }
  captured_[captured_count_++] = c;
  return true;
}

void GroundLink::send_captures() noexcept {
  for (std::size_t k = 0; k < captured_count_; ++k) {
    const CapturedImage& c = captured_[k];
    ml::CameraImageCaptured m;
    m.time_boot_ms = c.t >= boot_ ? static_cast<std::uint32_t>((c.t - boot_) / hal::kNsPerMs) : 0;
    m.time_utc = c.wall_ns > 0 ? static_cast<std::uint64_t>(c.wall_ns / 1000) : 0;
    // The place: through the hold's reference point when there is one (a map
    // shows it), else 0 (unknown); relative_alt is above W's floor either way.
    if (cfg_.have_reference && c.position_valid) {
      double lat = 0, lon = 0, alt = 0;
      control::geodetic_of(cfg_.reference, c.x, c.y, c.z, lat, lon, alt);
      m.lat = static_cast<std::int32_t>(std::lround(lat * 1e7));
      m.lon = static_cast<std::int32_t>(std::lround(lon * 1e7));
      m.alt = static_cast<std::int32_t>(std::lround(alt * 1000.0));
    }
    m.relative_alt = static_cast<std::int32_t>(std::lround(c.z * 1000.0));
    // The attitude as MAVLink's quaternion (w, x, y, z) of the FRD body in NED.
    const EulerFrd e = to_frd(c.roll, c.pitch, c.yaw);
    const Eigen::Quaterniond q = Eigen::AngleAxisd(e.yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(e.pitch, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(e.roll, Eigen::Vector3d::UnitX());
    m.q = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
    m.image_index = static_cast<std::int32_t>(std::min<std::int64_t>(c.id, std::numeric_limits<std::int32_t>::max()));
    m.camera_id = 0;  // deprecated in common.xml: the sender's component id says which camera
    m.capture_result = 1;  // stored
    // Where the image is in the vehicle's catalog (it stays on board; the
    // surveyor fetches the catalog after the flight).
    std::snprintf(m.file_url.data(), m.file_url.size(), "images/%010lld.pgm", static_cast<long long>(c.id));
    send(m);
    ++c_.captures_reported;
    // Its local pose, in the hold's own frame, for the operator.
    char text[96];
    if (c.position_valid) {
      std::snprintf(text, sizeof text, "capture %lld: x %.2f y %.2f z %.2f m yaw %.0f deg", static_cast<long long>(c.id),
                    c.x, c.y, c.z, c.yaw * 180.0 / 3.14159265358979323846);
    } else {
      std::snprintf(text, sizeof text, "capture %lld: position not valid", static_cast<long long>(c.id));
    }
    queue_statustext_long(mav::kSeverityInfo, text);
  }
  captured_count_ = 0;
}

void GroundLink::watch_sources(const GroundLinkInputs& in) noexcept {
  char text[51];
  for (std::size_t i = 0; i < in.sources.size(); ++i) {
    const GroundLinkInputs::SourceState& s = in.sources[i];
    if (!s.enabled || s.active == source_active_[i]) continue;
    source_active_[i] = s.active;
    const char* name = estimation::fusion::to_string(static_cast<estimation::fusion::Source>(i));
    if (s.active) {
      std::snprintf(text, sizeof text, "%s in use", name);
      queue_statustext(mav::kSeverityInfo, text);
    } else {
      std::snprintf(text, sizeof text, "%s out: %s", name, estimation::fusion::to_string(s.reason));
      queue_statustext(mav::kSeverityWarning, text);
    }
  }
}

void GroundLink::watch_flight(const GroundLinkInputs& in) noexcept {
  char text[51];
  if (!seen_flight_) {
    seen_flight_ = true;
    last_refusals_ = in.refusals;  // refusals from before the link started are not news
    last_armed_ = in.armed;
    last_phase_ = in.phase;
  }
  // Arming, disarming and each phase change go out at once, not up to a
  // period later: the image exits as soon as it has landed disarmed, and a
  // ground station should see that (and a hold's phase) before the link ends.
  if (in.armed != last_armed_ || in.phase != last_phase_) {
    last_armed_ = in.armed;
    last_phase_ = in.phase;
    for (const StreamId id : {kHeartbeat, kExtSysState}) {
      if (streams_[id].period != 0) streams_[id].next = in.now;
    }
  }
  if (in.latched != last_latched_ || (in.latched != control::FailsafeAction::none && in.latched_reasons != last_reasons_)) {
    if (in.latched == control::FailsafeAction::none) {
      queue_statustext(mav::kSeverityInfo, "failsafe cleared");
    } else {
      char reasons[64];
      const std::string_view r = control::describe_reasons(in.latched_reasons, reasons, sizeof reasons);
      const std::string_view a = control::to_string(in.latched);
      std::snprintf(text, sizeof text, "failsafe %.*s: %.*s", static_cast<int>(a.size()), a.data(),
                    static_cast<int>(r.size()), r.data());
      queue_statustext(mav::kSeverityCritical, text);
    }
    last_latched_ = in.latched;
    last_reasons_ = in.latched_reasons;
  }
  if (in.refusals != last_refusals_) {
    last_refusals_ = in.refusals;
    std::snprintf(text, sizeof text, "refused: %s", in.refusal != nullptr ? in.refusal : "");
    queue_statustext(mav::kSeverityError, text);
  }
}

void GroundLink::send_streams(const GroundLinkInputs& in) noexcept {
  const std::uint32_t boot_ms = static_cast<std::uint32_t>((in.now - boot_) / hal::kNsPerMs);
  for (std::size_t i = 0; i < kStreamCount; ++i) {
    Stream& s = streams_[i];
    if (s.period == 0 || in.now < s.next) continue;
    s.next = (s.next == 0 || in.now - s.next >= s.period) ? in.now + s.period : s.next + s.period;
    switch (static_cast<StreamId>(i)) {
      case kHeartbeat: {
        ml::Heartbeat hb;
        hb.type = mav::kTypeQuadrotor;
        hb.autopilot = mav::kAutopilotGeneric;
        hb.base_mode = base_mode_of(in);
        hb.custom_mode = static_cast<std::uint32_t>(in.phase);
        hb.system_status = system_status_of(in.phase);
        send(hb);
        break;
      }
      case kSysStatus: {
        ml::SysStatus ss;
        ss.voltage_battery = battery_millivolts(in);
        ss.current_battery = -1;
        ss.battery_remaining = battery_remaining_of(in);
        ss.errors_comm = saturate_u16(c_.decode_errors);
        send(ss);
        break;
      }
      case kBattery: {
        ml::BatteryStatus b;
        b.id = 0;
        b.battery_function = mav::kBatteryFunctionAll;
        b.type = mav::kBatteryTypeLipo;
        b.temperature = std::numeric_limits<std::int16_t>::max();  // unknown
        b.voltages.fill(0xFFFF);  // cells unknown: the pack's voltage in cell 0 (common.xml)
        b.voltages[0] = battery_millivolts(in);
        b.current_battery = -1;
        b.current_consumed = -1;
        b.energy_consumed = -1;
        b.battery_remaining = battery_remaining_of(in);
        send(b);
        break;
      }
      case kAttitude: {
        const EulerFrd e = to_frd(in.roll, in.pitch, in.yaw);
        const EulerFrd w = to_frd(in.roll_rate, in.pitch_rate, in.yaw_rate);
        ml::Attitude a;
        a.time_boot_ms = boot_ms;
        a.roll = static_cast<float>(e.roll);
        a.pitch = static_cast<float>(e.pitch);
        a.yaw = static_cast<float>(e.yaw);
        a.rollspeed = static_cast<float>(w.roll);
        a.pitchspeed = static_cast<float>(w.pitch);
        a.yawspeed = static_cast<float>(w.yaw);
        send(a);
        break;
      }
      case kLocalPosition: {
        if (!in.position_valid) break;
        const Ned p = to_ned(in.x, in.y, in.z);
        const Ned v = to_ned(in.vx, in.vy, in.vz);
        ml::LocalPositionNed l;
        l.time_boot_ms = boot_ms;
        l.x = static_cast<float>(p.north);
        l.y = static_cast<float>(p.east);
        l.z = static_cast<float>(p.down);
        l.vx = static_cast<float>(v.north);
        l.vy = static_cast<float>(v.east);
        l.vz = static_cast<float>(v.down);
        send(l);
        break;
      }
      case kExtSysState: {
        ml::ExtendedSysState x;
        x.landed_state = landed_state_of(in.phase);
        send(x);
        break;
      }
      case kMissionCurrentStream: send_mission_current(in); break;
      case kOrigin: {
        // The hold's reference point: W's origin, on its floor.
        const std::int32_t lat = static_cast<std::int32_t>(std::lround(cfg_.reference.latitude_deg * 1e7));
        const std::int32_t lon = static_cast<std::int32_t>(std::lround(cfg_.reference.longitude_deg * 1e7));
        const std::int32_t alt = static_cast<std::int32_t>(std::lround(cfg_.reference.altitude_m * 1e3));
        ml::GpsGlobalOrigin o;
        o.latitude = lat;
        o.longitude = lon;
        o.altitude = alt;
        send(o);
        ml::HomePosition h;
        h.latitude = lat;
        h.longitude = lon;
        h.altitude = alt;
        h.q = {1, 0, 0, 0};
        send(h);  // home: the origin itself (x, y, z and the approach 0)
        break;
      }
      case kTimesyncStream: {
        if (!link_alive_) break;  // nobody to answer
        ml::Timesync t;
        t.tc1 = 0;
        t.ts1 = in.now;
        send(t);
        break;
      }
      case kEstimatorStatus: {
        // ESTIMATOR_STATUS_FLAGS (common.xml): attitude from the autopilot with
        // the IMU; horizontal velocity and relative position while the position
        // is valid, absolute only with the tracker in use; vertical from the
        // heights; "constant position" while the position is not valid.
        namespace fu = estimation::fusion;
        auto active = [&](fu::Source src) { return in.sources[static_cast<std::size_t>(src)].active; };
        std::uint16_t flags = 0;
        if (in.imu_ok) flags |= 1;                             // ESTIMATOR_ATTITUDE
        if (in.position_valid) flags |= 2 | 8;                 // VELOCITY_HORIZ, POS_HORIZ_REL
        if (in.height_valid) flags |= 4;                       // VELOCITY_VERT
        if (in.position_valid && active(fu::Source::tracker)) flags |= 16;  // POS_HORIZ_ABS
        if (active(fu::Source::baro)) flags |= 32;             // POS_VERT_ABS
        if (active(fu::Source::mirror_height) || active(fu::Source::rangefinder)) flags |= 64;  // POS_VERT_AGL
        if (!in.position_valid) flags |= 128;                  // CONST_POS_MODE
        ml::EstimatorStatus e;
        e.time_usec = static_cast<std::uint64_t>(in.now / 1000);
        e.flags = flags;
        // The innovation test ratios are not reported (0): each source has its
        // own gate and dimension, and one ratio per axis would misstate them.
        e.pos_horiz_accuracy = static_cast<float>(in.position_sigma);
        e.pos_vert_accuracy = static_cast<float>(in.height_sigma);
        send(e);
        break;
      }
      case kStreamCount: break;
    }
  }
}

// The messages ground_link_mission.cpp and ground_link_params.cpp send.
template void GroundLink::send(const ml::MissionAck&) noexcept;
template void GroundLink::send(const ml::MissionRequestInt&) noexcept;
template void GroundLink::send(const ml::MissionItemInt&) noexcept;
template void GroundLink::send(const ml::MissionCount&) noexcept;
template void GroundLink::send(const ml::MissionCurrent&) noexcept;
template void GroundLink::send(const ml::MissionItemReached&) noexcept;
template void GroundLink::send(const ml::Timesync&) noexcept;
template void GroundLink::send(const ml::ParamValue&) noexcept;

}  // namespace firmware
