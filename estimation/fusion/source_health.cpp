#include "estimation/fusion/source_health.hpp"

#include <cmath>

namespace estimation::fusion {

SourceHealth::SourceHealth(const HealthConfig& config, bool enabled) : config_(config) {
  status_.enabled = enabled;
  status_.reason = enabled ? OutReason::never_seen : OutReason::disabled;
}

void SourceHealth::take_out(OutReason why, std::uint8_t detail) {
  if (status_.active) {
    ++status_.dropouts;
    on_probation_ = why != OutReason::timeout;
  } else if (why != OutReason::timeout) {
    on_probation_ = true;
  }
  status_.active = false;
  status_.reason = why;
  status_.detail = detail;
}

void SourceHealth::good(TimeNs t) {
  status_.score += config_.score_weight * (1.0 - status_.score);
  bad_in_a_row_ = 0;
  if (!status_.enabled || status_.active) return;
  if (status_.reason == OutReason::never_seen) {
    status_.active = true;
    status_.reason = OutReason::none;
    status_.detail = 0;
    return;
  }
  if (good_since_ < 0) good_since_ = t;
  if (!on_probation_ || t - good_since_ >= config_.holdoff) {
    status_.active = true;
    status_.reason = OutReason::none;
    status_.detail = 0;
    good_since_ = -1;
  } else {
    status_.reason = OutReason::holdoff;
  }
}

void SourceHealth::bad(TimeNs, OutReason why, std::uint8_t detail) {
  status_.score -= config_.score_weight * status_.score;
  good_since_ = -1;
  if (!status_.enabled) return;
  ++bad_in_a_row_;
  if (status_.active) {
    if (bad_in_a_row_ >= config_.bad_to_drop) take_out(why, detail);
  } else {
    status_.reason = why;
    status_.detail = detail;
    on_probation_ = true;
  }
}

void SourceHealth::on_invalid(TimeNs t, std::uint8_t detail) {
  ++status_.samples;
  ++status_.invalid;
  status_.last_sample = t;
  bad(t, OutReason::reported_invalid, detail);
}

bool SourceHealth::on_tested(TimeNs t, double nis, bool passed) {
  ++status_.samples;
  status_.last_sample = t;
  status_.last_nis = nis;
  if (std::isfinite(nis)) {
    ++status_.tested;
    status_.mean_nis += (nis - status_.mean_nis) / static_cast<double>(status_.tested);
  }
  if (!passed) {
    ++status_.rejected;
    bad(t, OutReason::innovation, 0);
    return false;
  }
  // Decide on the state before this sample: a source coming back is watched,
  // not fused, until its hold-off has passed.
  const bool was_active = status_.active;
  const bool first = status_.reason == OutReason::never_seen;
  good(t);
  return status_.active && (was_active || first);
}

void SourceHealth::force_active(TimeNs t) {
  if (!status_.enabled) return;
  status_.active = true;
  status_.reason = OutReason::none;
  status_.detail = 0;
  bad_in_a_row_ = 0;
  good_since_ = -1;
  on_probation_ = false;
  status_.last_sample = t;
}

void SourceHealth::on_unjudged(TimeNs t) {
  ++status_.samples;
  status_.last_sample = t;
}

void SourceHealth::on_used(TimeNs t) {
  ++status_.used;
  status_.last_used = t;
}

void SourceHealth::check_timeout(TimeNs now) {
  if (!status_.enabled || status_.reason == OutReason::never_seen) return;
  if (now - status_.last_sample > config_.timeout) {
    take_out(OutReason::timeout, 0);
    good_since_ = -1;
  }
}

}  // namespace estimation::fusion
