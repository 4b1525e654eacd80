// GroundLink's mission protocol (mavlink.io/en/services/mission.html) and
// TIMESYNC: the upload assembled item by item into storage sized at
// construction, validated on this thread, and handed to the flight; the
// download from the items the vehicle has; clear; set current.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "firmware/ground_link/ground_link.hpp"

namespace firmware {

namespace ml = drivers::mavlink;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

bool local_frame(int frame) { return frame == control::kFrameLocalNed || frame == control::kFrameLocalEnu; }

// MISSION_ITEM_INT's x and y: metres * 1e4 in a local frame, degrees * 1e7 in a global one, as is otherwise.
control::PlanItem plan_item_of(const ml::MissionItemInt& m) {
  control::PlanItem p;
  p.command = m.command;
  p.frame = m.frame;
  p.params[0] = m.param1;
  p.params[1] = m.param2;
  p.params[2] = m.param3;
  p.params[3] = m.param4;
  const double scale = local_frame(m.frame) ? 1e-4 : control::is_global_frame(m.frame) ? 1e-7 : 1.0;
  p.params[4] = m.x * scale;
  p.params[5] = m.y * scale;
  p.params[6] = m.z;
  // MAVLink leaves unused parameters NaN; the builder needs finite numbers where it reads them.
  for (double& v : p.params) {
    if (!std::isfinite(v)) v = 0;
  }
  return p;
}

std::uint8_t result_for_field(const char* field) {
  const std::string_view f = field;
  if (f == "frame") return mav::kMissionUnsupportedFrame;
  if (f == "command") return mav::kMissionUnsupported;
  if (f == "params[4]") return mav::kMissionInvalidParam5;
  if (f == "params[5]") return mav::kMissionInvalidParam6;
  if (f == "params[6]") return mav::kMissionInvalidParam7;
  return mav::kMissionInvalid;
}

std::int32_t scaled(double v, double scale) {
  const double s = std::round(v * scale);
  return s > 2147483647.0 ? 2147483647 : s < -2147483648.0 ? -2147483647 - 1 : static_cast<std::int32_t>(s);
}

}  // namespace

GroundLink::Deny GroundLink::authorise(const ml::Frame& f, bool rejected, ml::MavlinkError why) const noexcept {
  if (rejected) {
    switch (why) {
      case ml::MavlinkError::bad_signature: return Deny::bad_signature;
      case ml::MavlinkError::replayed_timestamp: return Deny::replayed;
      case ml::MavlinkError::stale_timestamp: return Deny::stale;
      default: return Deny::other;
    }
  }
  if (!cfg_.have_key) return Deny::no_key;
  if (f.auth != ml::Auth::verified) return Deny::not_signed;
  return Deny::none;
}

void GroundLink::set_mission(const control::Mission& m) noexcept {
  // Items in MAV_FRAME_LOCAL_NED: take-off, the speed, each waypoint (and its capture), the landing.
  std::size_t n = 0;
  auto add = [&](std::uint16_t command, std::uint8_t frame) -> ml::MissionItemInt* {
    if (n >= active_.size()) return nullptr;
    ml::MissionItemInt& it = active_[n];
    it = ml::MissionItemInt{};
    it.seq = static_cast<std::uint16_t>(n);
    it.command = command;
    it.frame = frame;
    it.autocontinue = 1;
    ++n;
    return &it;
  };
  if (ml::MissionItemInt* t = add(mav::kCmdNavTakeoff, control::kFrameLocalNed)) t->z = static_cast<float>(-m.takeoff_height);
  if (ml::MissionItemInt* s = add(mav::kCmdDoChangeSpeed, control::kFrameMission)) {
    s->param1 = 1;  // ground speed
    s->param2 = static_cast<float>(m.speed);
    s->param3 = -1;
  }
  std::size_t wp = 0;
  for (const control::Waypoint& w : m.waypoints) {
    const std::size_t seq = n;
    ml::MissionItemInt* it = add(mav::kCmdNavWaypoint, control::kFrameLocalNed);
    if (it == nullptr || wp >= active_wp_item_.size()) break;
    const Ned p = to_ned(w.x, w.y, w.z);
    it->x = scaled(p.north, 1e4);
    it->y = scaled(p.east, 1e4);
    it->z = static_cast<float>(p.down);
    it->param1 = static_cast<float>(w.hold_s);
    it->param4 = static_cast<float>(w.yaw * kRadToDeg);  // as the .plan reader takes params[3]
    active_wp_item_[wp++] = static_cast<std::uint16_t>(seq);
    if (w.capture) {
      if (ml::MissionItemInt* c = add(mav::kCmdImageStartCapture, control::kFrameMission)) c->param3 = 1;
    }
  }
  if (m.land) add(mav::kCmdNavLand, control::kFrameLocalNed);
  active_count_ = n;
  active_waypoints_ = wp;
}

void GroundLink::waypoint_reached(int waypoint) noexcept {
  if (waypoint < 0 || static_cast<std::size_t>(waypoint) >= active_waypoints_) return;
  if (reached_count_ == reached_.size()) return;  // more than 8 within one step: the ground sees MISSION_CURRENT move on
  reached_[reached_count_++] = active_wp_item_[static_cast<std::size_t>(waypoint)];
}

void GroundLink::send_mission_ack(std::uint8_t sys, std::uint8_t comp, std::uint8_t result, std::uint8_t type) noexcept {
  ml::MissionAck a;
  a.target_system = sys;
  a.target_component = comp;
  a.type = result;
  a.mission_type = type;
  send(a);
}

void GroundLink::send_mission_request() noexcept {
  ml::MissionRequestInt r;
  r.seq = xfer_next_;
  r.target_system = peer_sys_;
  r.target_component = peer_comp_;
  r.mission_type = mav::kMissionTypeMission;
  send(r);
}

void GroundLink::refuse_upload(std::uint8_t result, const char* text) noexcept {
  ++c_.mission_uploads_refused;
  send_mission_ack(peer_sys_, peer_comp_, result);
  last_ack_sys_ = peer_sys_;
  last_ack_comp_ = peer_comp_;
  last_ack_result_ = result;
  last_ack_count_ = xfer_count_;
  have_last_ack_ = true;
  queue_statustext_long(mav::kSeverityError, text);
  xfer_ = Xfer::idle;
  builder_.reset();
}

void GroundLink::handle_mission(const ml::Frame& f, bool rejected, ml::MavlinkError why,
                                const GroundLinkInputs& in) noexcept {
  // Targets: every mission message but MISSION_ACK's target fields sit at the same place after decoding.
  std::uint8_t target = 0, type = mav::kMissionTypeMission;
  bool changes = true;
  switch (f.msgid) {
    case ml::MissionCount::kId: {
      ml::MissionCount m;
      ml::unpack(f.payload.data(), m);
      target = m.target_system;
      type = m.mission_type;
      break;
    }
    case ml::MissionItemInt::kId: {
      ml::MissionItemInt m;
      ml::unpack(f.payload.data(), m);
      target = m.target_system;
      type = m.mission_type;
      break;
    }
    case ml::MissionClearAll::kId: {
      ml::MissionClearAll m;
      ml::unpack(f.payload.data(), m);
      target = m.target_system;
      type = m.mission_type;
      break;
    }
    case ml::MissionSetCurrent::kId: {
      ml::MissionSetCurrent m;
      ml::unpack(f.payload.data(), m);
      target = m.target_system;
      break;
    }
    case ml::MissionRequestList::kId: {
      ml::MissionRequestList m;
      ml::unpack(f.payload.data(), m);
      target = m.target_system;
      type = m.mission_type;
      changes = false;
      break;
    }
    case ml::MissionRequestInt::kId: {
      ml::MissionRequestInt m;
      ml::unpack(f.payload.data(), m);
      target = m.target_system;
      type = m.mission_type;
      changes = false;
      break;
    }
    case ml::MissionAck::kId: {
      ml::MissionAck m;
      ml::unpack(f.payload.data(), m);
      target = m.target_system;
      type = m.mission_type;
      changes = false;
      break;
    }
    default: return;
  }
  if (target != 0 && target != cfg_.system_id) {
    ++c_.mission_not_for_us;
    return;
  }
  if (changes) {
    const Deny d = authorise(f, rejected, why);
    if (d != Deny::none) {
      const char* reason = "";
      switch (d) {
        case Deny::no_key: ++c_.mission_other_rejection; reason = "no vehicle key"; break;
        case Deny::not_signed: ++c_.mission_unsigned; reason = "unsigned"; break;
        case Deny::bad_signature: ++c_.mission_bad_signature; reason = ml::to_string(why); break;
        case Deny::replayed: ++c_.mission_replayed; reason = ml::to_string(why); break;
        case Deny::stale: ++c_.mission_stale; reason = ml::to_string(why); break;
        default: ++c_.mission_other_rejection; reason = ml::to_string(why); break;  // kOther
        case Deny::none: break;
      }
      // An item of an upload in progress is only dropped (a forged one must not cancel the real upload);
      // a count, clear or set-current is answered.
      if (f.msgid != ml::MissionItemInt::kId) {
        if (f.msgid != ml::MissionSetCurrent::kId) send_mission_ack(f.system_id, f.component_id, mav::kMissionDenied, type);
        char text[51];
        std::snprintf(text, sizeof text, "mission change denied: %s", reason);
        queue_statustext(mav::kSeverityWarning, text);
      }
      return;
    }
  }
  // Only the mission; a request for the fence or rally points gets an empty list.
  if (type != mav::kMissionTypeMission && !(f.msgid == ml::MissionClearAll::kId && type == mav::kMissionTypeAll)) {
    ++c_.mission_unsupported_type;
    if (f.msgid == ml::MissionRequestList::kId) {
      ml::MissionCount c;
      c.count = 0;
      c.target_system = f.system_id;
      c.target_component = f.component_id;
      c.mission_type = type;
      send(c);
    } else if (f.msgid == ml::MissionCount::kId || f.msgid == ml::MissionClearAll::kId) {
      send_mission_ack(f.system_id, f.component_id, mav::kMissionUnsupported, type);
    }
    return;
  }
  switch (f.msgid) {
    case ml::MissionCount::kId: mission_count(f, in); return;
    case ml::MissionItemInt::kId: mission_item(f); return;
    case ml::MissionRequestInt::kId: mission_request(f); return;
    case ml::MissionClearAll::kId:
      ++c_.mission_clears;
      if (xfer_ == Xfer::handing_over || in.armed) {
        ++c_.mission_busy;
        send_mission_ack(f.system_id, f.component_id, mav::kMissionDenied, type);
        queue_statustext(mav::kSeverityWarning, in.armed ? "mission clear denied: flying" : "mission clear denied: busy");
        return;
      }
      if (!commands_.offer_mission(nullptr)) {
        ++c_.mission_busy;
        send_mission_ack(f.system_id, f.component_id, mav::kMissionDenied, type);
        return;
      }
      peer_sys_ = f.system_id;
      peer_comp_ = f.component_id;
      clearing_ = true;
      xfer_ = Xfer::handing_over;
      builder_.reset();
      return;
    case ml::MissionSetCurrent::kId: {
      ml::MissionSetCurrent m;
      ml::unpack(f.payload.data(), m);
      ++c_.mission_set_current;
      // The waypoint at or after the item (a capture or speed item means the waypoint that follows it).
      int wp = -1;
      for (std::size_t i = 0; i < active_waypoints_; ++i) {
        if (active_wp_item_[i] >= m.seq) {
          wp = static_cast<int>(i);
          break;
        }
      }
      if (wp < 0) {
        char text[51];
        std::snprintf(text, sizeof text, "set current: item %u is no waypoint", static_cast<unsigned>(m.seq));
        queue_statustext(mav::kSeverityWarning, text);
      } else {
        commands_.set_current_waypoint(wp);
      }
      mission_current_now_ = true;  // answered with MISSION_CURRENT (the flight's refusal follows as a STATUSTEXT)
      return;
    }
    case ml::MissionRequestList::kId: {
      if (xfer_ == Xfer::uploading || xfer_ == Xfer::handing_over) {
        ++c_.mission_busy;  // one transfer at a time: the ground station asks again
        return;
      }
      ++c_.mission_downloads;
      peer_sys_ = f.system_id;
      peer_comp_ = f.component_id;
      ml::MissionCount c;
      c.count = static_cast<std::uint16_t>(active_count_);
      c.target_system = peer_sys_;
      c.target_component = peer_comp_;
      send(c);
      xfer_count_ = c.count;
      xfer_ = active_count_ == 0 ? Xfer::idle : Xfer::downloading;
      xfer_deadline_ = in.now + cfg_.mission_timeout;
      xfer_retries_ = 0;
      return;
    }
    case ml::MissionAck::kId:
      if (xfer_ == Xfer::downloading && f.system_id == peer_sys_) xfer_ = Xfer::idle;  // the download is done
      return;
    default: return;
  }
}

void GroundLink::mission_count(const ml::Frame& f, const GroundLinkInputs& in) noexcept {
  ml::MissionCount m;
  ml::unpack(f.payload.data(), m);
  const bool same_peer = f.system_id == peer_sys_ && f.component_id == peer_comp_;
  if (xfer_ == Xfer::handing_over || (xfer_ == Xfer::uploading && !same_peer)) {
    ++c_.mission_busy;
    send_mission_ack(f.system_id, f.component_id, mav::kMissionDenied);
    queue_statustext(mav::kSeverityWarning, "mission upload denied: another transfer is running");
    return;
  }
  ++c_.mission_uploads;
  peer_sys_ = f.system_id;
  peer_comp_ = f.component_id;
  xfer_count_ = m.count;
  xfer_next_ = 0;
  have_last_ack_ = false;
  if (in.armed) {
    refuse_upload(mav::kMissionDenied, "mission upload denied: flying (land first)");
    return;
  }
  if (m.count == 0) {  // an empty upload clears the mission
    if (!commands_.offer_mission(nullptr)) {
      refuse_upload(mav::kMissionDenied, "mission upload denied: busy");
      return;
    }
    clearing_ = true;
    xfer_ = Xfer::handing_over;
    return;
  }
  if (m.count > staging_.size()) {
    char text[80];
    std::snprintf(text, sizeof text, "mission upload refused: %u items, at most %zu", static_cast<unsigned>(m.count),
                  staging_.size());
    refuse_upload(mav::kMissionNoSpace, text);
    return;
  }
  builder_.emplace(staging_mission_, cfg_.have_reference ? &cfg_.reference : nullptr);
  xfer_ = Xfer::uploading;
  xfer_retries_ = 0;
  xfer_deadline_ = in.now + cfg_.mission_timeout;
  send_mission_request();
}

void GroundLink::mission_item(const ml::Frame& f) noexcept {
  ml::MissionItemInt m;
  ml::decode(f, m);
  ++c_.mission_items_in;
  if (xfer_ != Xfer::uploading || f.system_id != peer_sys_ || f.component_id != peer_comp_) {
    // The ground station did not get our final answer and sends its last item again: repeat it.
    if (xfer_ == Xfer::idle && have_last_ack_ && f.system_id == last_ack_sys_ && m.seq + 1 == last_ack_count_) {
      send_mission_ack(last_ack_sys_, last_ack_comp_, last_ack_result_);
    } else {
      ++c_.mission_items_out_of_sequence;
    }
    return;
  }
  if (m.seq != xfer_next_) {
    ++c_.mission_items_out_of_sequence;
    if (m.seq > xfer_next_) send_mission_request();  // one was lost: ask for it again
    return;                                         // an earlier one again: ours is on its way
  }
  char text[120];
  const std::size_t waypoint = builder_->waypoints();
  control::PlanItemError e;
  if (m.command == mav::kCmdNavWaypoint && waypoint >= staging_wp_item_.size()) {
    e = {"command", "more waypoints than the mission may have"};
  } else {
    e = builder_->add(plan_item_of(m));
  }
  if (!e.ok()) {
    std::snprintf(text, sizeof text, "mission refused: item %u (waypoint %zu): field '%s': %s",
                  static_cast<unsigned>(m.seq), waypoint, e.field, e.what);
    refuse_upload(std::string_view(e.field) == "command" && std::string_view(e.what).find("unsupported") == 0
                      ? mav::kMissionUnsupported
                      : result_for_field(e.field),
                  text);
    return;
  }
  staging_[m.seq] = m;
  if (m.command == mav::kCmdNavWaypoint) staging_wp_item_[waypoint] = m.seq;
  ++xfer_next_;
  xfer_retries_ = 0;
  xfer_deadline_ = 0;  // re-armed by mission_step from this step's time
  if (xfer_next_ < xfer_count_) {
    send_mission_request();
  } else {
    finish_upload();
  }
}

void GroundLink::finish_upload() noexcept {
  if (const control::PlanItemError e = builder_->finish(); !e.ok()) {
    char text[120];
    std::snprintf(text, sizeof text, "mission refused: %s", e.what);
    refuse_upload(mav::kMissionInvalid, text);
    return;
  }
  // The file missions' validation (the fence, heights, speed, holds). Only a
  // refusal allocates (its message), on this thread, never the control loop's.
  if (const hal::kit::Status valid = control::validate_mission(staging_mission_, limits_); !valid) {
    const char* bad = valid.error().c_str();
    char text[hal::kit::Error::kCapacity + 64];  // the prefix, two numbers and the reason
    unsigned wp = 0;
    const char* colon = std::strchr(bad, ':');
    if (std::sscanf(bad, "waypoint %u", &wp) == 1 && wp < builder_->waypoints() && colon != nullptr) {
      // "item 4 (waypoint 1): field 'z': ..." (the item the ground station knows it by).
      std::snprintf(text, sizeof text, "mission refused: item %u (waypoint %u)%s",
                    static_cast<unsigned>(staging_wp_item_[wp]), wp, colon);
    } else {
      std::snprintf(text, sizeof text, "mission refused: %s", bad);
    }
    refuse_upload(mav::kMissionInvalid, text);
    return;
  }
  if (!commands_.offer_mission(&staging_mission_)) {
    refuse_upload(mav::kMissionDenied, "mission upload denied: the flight is busy");
    return;
  }
  clearing_ = false;
  xfer_ = Xfer::handing_over;
}

// A return to a captured image: the planner builds the mission into
// staging_mission_ (its waypoints reserved at construction), the uploads'
// validation checks it, and the flight takes it as it takes an upload; the
// COMMAND_ACK follows the hand-over (mission_step). The text goes out first.
void GroundLink::answer_revisit(std::uint8_t result, CommandDenial why, const char* text, std::uint8_t severity) noexcept {
  ml::CommandAck ack;
  ack.command = mav::kCmdRevisitImage;
  ack.target_system = revisit_sys_;
  ack.target_component = revisit_comp_;
  ack.result = result;
  ack.result_param2 = static_cast<std::int32_t>(why);
  if (result == mav::kResultAccepted) {
    ++c_.revisits_accepted;
  } else {
    ++c_.revisits_denied;
  }
  send(ack);
  queue_statustext_long(severity, text);
}

void GroundLink::handle_revisit(const ml::Frame& f, float image_id, float standoff) noexcept {
  ++c_.revisits;
  revisit_sys_ = f.system_id;
  revisit_comp_ = f.component_id;
  char text[hal::kit::Error::kCapacity + 96];
  if (xfer_ != Xfer::idle) {  // an upload, a download or a hand-over: one mission change at a time
    ++c_.mission_busy;
    answer_revisit(mav::kResultTemporarilyRejected, CommandDenial::none, "revisit: busy with a mission transfer, try again",
                   mav::kSeverityInfo);
    return;
  }
  if (planner_ == nullptr) {
    answer_revisit(mav::kResultDenied, CommandDenial::no_catalog, "revisit denied: no catalog", mav::kSeverityWarning);
    return;
  }
  // param1: the id, a whole number a float holds exactly.
  if (!std::isfinite(image_id) || image_id < 1.0f || image_id > 16777216.0f || image_id != std::floor(image_id)) {
    answer_revisit(mav::kResultDenied, CommandDenial::invalid, "revisit denied: param1 must be an image id >= 1",
                   mav::kSeverityWarning);
    return;
  }
  const auto id = static_cast<std::int64_t>(image_id);
  char why[96] = "";
  const double h = std::isnan(standoff) ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(standoff);
  switch (planner_->plan(id, h, staging_mission_, why, sizeof why)) {
    case RevisitOutcome::planned: break;
    case RevisitOutcome::unknown_image:
      std::snprintf(text, sizeof text, "revisit denied: no image %lld in the catalog", static_cast<long long>(id));
      answer_revisit(mav::kResultDenied, CommandDenial::unknown_image, text, mav::kSeverityWarning);
      return;
    case RevisitOutcome::invalid:
      std::snprintf(text, sizeof text, "revisit %lld refused: %s", static_cast<long long>(id), why);
      answer_revisit(mav::kResultDenied, CommandDenial::mission_refused, text, mav::kSeverityError);
      return;
  }
  // The uploads' validation (the fence, heights, speed, holds), naming the
  // waypoint and field. Only a refusal allocates (its message).
  if (const hal::kit::Status valid = control::validate_mission(staging_mission_, limits_); !valid) {
    std::snprintf(text, sizeof text, "revisit %lld refused: %s", static_cast<long long>(id), valid.error().c_str());
    answer_revisit(mav::kResultDenied, CommandDenial::mission_refused, text, mav::kSeverityError);
    return;
  }
  if (!commands_.offer_mission(&staging_mission_)) {
    ++c_.mission_busy;
    answer_revisit(mav::kResultTemporarilyRejected, CommandDenial::none, "revisit: the flight is busy, try again",
                   mav::kSeverityInfo);
    return;
  }
  revisit_ = true;
  revisit_id_ = id;
  clearing_ = false;
  xfer_ = Xfer::handing_over;
}

void GroundLink::mission_request(const ml::Frame& f) noexcept {
  ml::MissionRequestInt r;
  ml::unpack(f.payload.data(), r);
  if (r.seq >= active_count_) {
    send_mission_ack(f.system_id, f.component_id, mav::kMissionInvalidSequence);
    return;
  }
  ml::MissionItemInt it = active_[r.seq];
  it.target_system = f.system_id;
  it.target_component = f.component_id;
  it.mission_type = mav::kMissionTypeMission;
  send(it);
  if (xfer_ == Xfer::downloading) {
    xfer_retries_ = 0;
    xfer_deadline_ = 0;
  }
}

void GroundLink::mission_step(const GroundLinkInputs& in) noexcept {
  switch (xfer_) {
    case Xfer::idle: break;
    case Xfer::uploading:
    case Xfer::downloading:
      if (xfer_deadline_ == 0) {
        xfer_deadline_ = in.now + cfg_.mission_timeout;
      } else if (in.now >= xfer_deadline_) {
        if (xfer_retries_ >= cfg_.mission_retries) {
          ++c_.mission_timeouts;
          if (xfer_ == Xfer::uploading) {
            char text[80];
            std::snprintf(text, sizeof text, "mission upload timed out waiting for item %u",
                          static_cast<unsigned>(xfer_next_));
            refuse_upload(mav::kMissionOperationCancelled, text);
          } else {
            xfer_ = Xfer::idle;  // the download: the ground station stopped asking
          }
          break;
        }
        ++xfer_retries_;
        ++c_.mission_retries;
        xfer_deadline_ = in.now + cfg_.mission_timeout;
        if (xfer_ == Xfer::uploading) {
          send_mission_request();
        } else {
          ml::MissionCount c;
          c.count = static_cast<std::uint16_t>(active_count_);
          c.target_system = peer_sys_;
          c.target_component = peer_comp_;
          send(c);
        }
      }
      break;
    case Xfer::handing_over:
      if (revisit_) {
        const HandoverState h = commands_.handover();
        if (h == HandoverState::pending) break;
        char text[64];
        if (h == HandoverState::accepted) {
          set_mission(staging_mission_);  // what a download now returns
          have_last_ack_ = false;
          std::snprintf(text, sizeof text, "revisit of image %lld loaded: start it", static_cast<long long>(revisit_id_));
          answer_revisit(mav::kResultAccepted, CommandDenial::none, text, mav::kSeverityInfo);
        } else {
          std::snprintf(text, sizeof text, "revisit of image %lld refused: the flight is armed",
                        static_cast<long long>(revisit_id_));
          answer_revisit(mav::kResultTemporarilyRejected, CommandDenial::not_now, text, mav::kSeverityError);
        }
        revisit_ = false;
        xfer_ = Xfer::idle;
        break;
      }
      switch (commands_.handover()) {
        case HandoverState::pending: break;
        case HandoverState::accepted:
          if (clearing_) {
            active_count_ = 0;
            active_waypoints_ = 0;
            queue_statustext(mav::kSeverityInfo, "mission cleared");
          } else {
            for (std::size_t i = 0; i < xfer_count_; ++i) active_[i] = staging_[i];
            for (std::size_t i = 0; i < builder_->waypoints(); ++i) active_wp_item_[i] = staging_wp_item_[i];
            active_count_ = xfer_count_;
            active_waypoints_ = builder_->waypoints();
            ++c_.mission_uploads_accepted;
            char text[51];
            std::snprintf(text, sizeof text, "mission accepted: %zu waypoints", active_waypoints_);
            queue_statustext(mav::kSeverityInfo, text);
          }
          send_mission_ack(peer_sys_, peer_comp_, mav::kMissionAccepted);
          last_ack_sys_ = peer_sys_;
          last_ack_comp_ = peer_comp_;
          last_ack_result_ = mav::kMissionAccepted;
          last_ack_count_ = clearing_ ? 0 : xfer_count_;
          have_last_ack_ = !clearing_;
          xfer_ = Xfer::idle;
          builder_.reset();
          break;
        case HandoverState::refused:
          if (!clearing_) ++c_.mission_uploads_refused;
          send_mission_ack(peer_sys_, peer_comp_, mav::kMissionDenied);
          queue_statustext(mav::kSeverityError, clearing_ ? "mission clear refused: the flight is armed"
                                                          : "mission refused: the flight is armed");
          xfer_ = Xfer::idle;
          builder_.reset();
          break;
      }
      break;
  }
  for (std::size_t i = 0; i < reached_count_; ++i) {
    ml::MissionItemReached r;
    r.seq = reached_[i];
    send(r);
  }
  reached_count_ = 0;
  if (mission_current_now_) {
    mission_current_now_ = false;
    send_mission_current(in);
  }
}

void GroundLink::send_mission_current(const GroundLinkInputs& in) noexcept {
  ml::MissionCurrent m;
  m.total = static_cast<std::uint16_t>(active_count_);
  if (in.waypoint >= 0 && static_cast<std::size_t>(in.waypoint) < active_waypoints_) {
    m.seq = active_wp_item_[static_cast<std::size_t>(in.waypoint)];
  }
  if (active_count_ == 0) {
    m.mission_state = mav::kMissionStateNoMission;
  } else if (in.armed) {
    m.mission_state = mav::kMissionStateActive;
  } else if (in.phase == control::FlightPhase::disarmed) {
    m.mission_state = mav::kMissionStateComplete;
  } else {
    m.mission_state = mav::kMissionStateNotStarted;
  }
  send(m);
}

void GroundLink::handle_timesync(const ml::Frame& f, const GroundLinkInputs& in) noexcept {
  ml::Timesync t;
  ml::decode(f, t);
  if (t.target_system != 0 && t.target_system != cfg_.system_id) return;  // another vehicle's exchange
  if (t.tc1 == 0) {  // a request: answer with our clock
    ml::Timesync a;
    a.tc1 = in.now;
    a.ts1 = t.ts1;
    a.target_system = f.system_id;
    a.target_component = f.component_id;
    send(a);
    ++c_.timesync_requests_answered;
    return;
  }
  // An answer to our request (ts1 our time when we sent it, tc1 the ground's clock when it answered).
  // It sets the clock offset that puts its sender's fixes on our clock, so, as
  // the fixes themselves, it counts only signed with the vehicle key when we
  // have one: a forged answer would shift the offset and have that sender's
  // fixes refused as stale or future (or, within the limits, misplaced in time).
  if (cfg_.have_key && f.auth != ml::Auth::verified) {
    ++c_.timesync_unsigned;
    return;
  }
  const hal::TimeNs rtt = in.now - t.ts1;
  if (t.ts1 <= 0 || rtt < 0 || rtt > 500 * hal::kNsPerMs) {
    ++c_.timesync_rejected;  // not ours, or too slow to say anything about the offset
    return;
  }
  const hal::TimeNs offset = t.ts1 + rtt / 2 - t.tc1;  // ours = theirs + offset
  // The sender's entry, or a free one (all taken: the first is reused).
  ClockOffset* o = nullptr;
  for (ClockOffset& c : offsets_) {
    if (c.valid && c.system == f.system_id) {
      o = &c;
      break;
    }
  }
  const bool known = o != nullptr;
  for (ClockOffset& c : offsets_) {
    if (o == nullptr && !c.valid) o = &c;
  }
  if (o == nullptr) o = &offsets_[0];
  if (known) {
    o->offset += (offset - o->offset) / 4;  // a mild filter: a quarter of each change
  } else {
    o->system = f.system_id;
    o->offset = offset;  // the first sample as is
    o->valid = true;
  }
  ++c_.timesync_offsets;
}

}  // namespace firmware
