// GroundLink's parameter protocol (mavlink.io/en/services/parameter.html):
// PARAM_REQUEST_LIST sends every parameter, paced; PARAM_REQUEST_READ one, by
// index or by name; PARAM_SET changes a settable one (signed only) and is
// answered, changed or not, with the PARAM_VALUE the vehicle now holds, which
// is how a ground station learns the outcome. The table is built once, at
// construction; nothing here allocates.
#include <cmath>
#include <cstdio>

#include "firmware/ground_link/ground_link.hpp"

namespace firmware {

namespace ml = drivers::mavlink;

namespace {
constexpr std::uint8_t kParamTypeReal32 = 9;  // MAV_PARAM_TYPE_REAL32
}  // namespace

int GroundLink::find_param(const std::array<char, 16>& id) const noexcept {
  for (std::size_t i = 0; i < params_.size(); ++i) {
    if (params_[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

bool GroundLink::param_for_us(std::uint8_t system, std::uint8_t component) noexcept {
  const bool ours = (system == 0 || system == cfg_.system_id) && (component == 0 || component == cfg_.component_id);
  if (!ours) ++c_.param_not_for_us;  // another vehicle's (or component's): not ours to answer
  return ours;
}

void GroundLink::queue_param_answer(std::size_t index) noexcept {
  for (std::size_t k = 0; k < param_answer_count_; ++k) {
    if (param_answers_[k] == index) return;  // already due this step
  }
  if (param_answer_count_ < param_answers_.size()) param_answers_[param_answer_count_++] = static_cast<std::uint16_t>(index);
}

void GroundLink::send_param(std::size_t index) noexcept {
  const LinkParameter& p = params_[index];
  ml::ParamValue v;
  v.param_id = p.id;
  v.param_value = p.value;
  v.param_type = kParamTypeReal32;
  v.param_count = static_cast<std::uint16_t>(params_.size());
  v.param_index = static_cast<std::uint16_t>(index);
  send(v);
  ++c_.param_values_out;
}

void GroundLink::handle_param(const ml::Frame& f, bool rejected, ml::MavlinkError why,
                              const GroundLinkInputs& in) noexcept {
  switch (f.msgid) {
    case ml::ParamRequestList::kId: {
      ml::ParamRequestList r;
      ml::unpack(f.payload.data(), r);
      if (!param_for_us(r.target_system, r.target_component)) return;
      ++c_.param_lists;
      param_listing_ = true;  // a new request starts the list again
      param_next_ = 0;
      param_due_ = in.now;
      return;
    }
    case ml::ParamRequestRead::kId: {
      ml::ParamRequestRead r;
      ml::unpack(f.payload.data(), r);
      if (!param_for_us(r.target_system, r.target_component)) return;
      ++c_.param_reads;
      // param_index -1: by name; else the index (the name is then ignored, as the protocol says).
      const int i = r.param_index >= 0 ? (r.param_index < static_cast<int>(params_.size()) ? r.param_index : -1)
                                       : find_param(r.param_id);
      if (i < 0) {
        ++c_.param_unknown;  // no answer: the protocol's way of saying there is none
        return;
      }
      queue_param_answer(static_cast<std::size_t>(i));
      return;
    }
    case ml::ParamSet::kId: param_set(f, rejected, why, in); return;
    default: return;
  }
}

void GroundLink::param_set(const ml::Frame& f, bool rejected, ml::MavlinkError why, const GroundLinkInputs& in) noexcept {
  ml::ParamSet s;
  ml::unpack(f.payload.data(), s);
  if (!param_for_us(s.target_system, s.target_component)) return;
  ++c_.param_sets;
  char text[51];
  char id[17] = {};
  for (std::size_t k = 0; k < 16; ++k) id[k] = s.param_id[k];
  const int i = find_param(s.param_id);
  if (i < 0) {
    ++c_.param_unknown;
    std::snprintf(text, sizeof text, "param %s: unknown", id);
    queue_statustext(mav::kSeverityWarning, text);
    return;
  }
  LinkParameter& p = params_[static_cast<std::size_t>(i)];
  const char* reason = nullptr;
  switch (authorise(f, rejected, why)) {
    case Deny::none: break;
    case Deny::no_key: reason = "no vehicle key"; break;
    case Deny::not_signed: reason = "unsigned"; break;
    default: reason = ml::to_string(why); break;
  }
  if (reason != nullptr) {
    ++c_.param_set_denied;
  } else if (p.read_only) {
    ++c_.param_set_read_only;
    reason = "read-only (the vehicle description's)";
  } else if (!std::isfinite(s.param_value) || s.param_value < p.min || s.param_value > p.max) {
    ++c_.param_set_out_of_range;
    reason = "out of range";
  }
  if (reason != nullptr) {
    std::snprintf(text, sizeof text, "param %s: %s", id, reason);
    queue_statustext(mav::kSeverityWarning, text);
  } else {
    ++c_.param_sets_accepted;
    p.value = s.param_value;
    if (static_cast<std::size_t>(i) >= first_rate_param_) apply_stream_rate(static_cast<std::size_t>(i), in);
  }
  // Changed or not, the ground station hears the value the vehicle holds.
  queue_param_answer(static_cast<std::size_t>(i));
}

void GroundLink::param_step(const GroundLinkInputs& in) noexcept {
  for (std::size_t k = 0; k < param_answer_count_; ++k) send_param(param_answers_[k]);
  param_answer_count_ = 0;
  if (!param_listing_) return;
  // At most one a step, at param_period_ (a step that came late catches up by one, not by a burst).
  if (in.now < param_due_) return;
  send_param(param_next_);
  param_due_ = std::max(param_due_ + param_period_, in.now);
  if (++param_next_ >= params_.size()) param_listing_ = false;
}

}  // namespace firmware
