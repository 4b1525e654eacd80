#pragma once
// The health of one source, and the rule that takes it out and back in.
//
// Each sample is judged good (the source calls it a measurement, and it
// passes the innovation test against the other sources) or bad. A bad
// sample is never fused. A source in use is taken out after `bad_to_drop`
// bad samples in a row, or when no sample has come for `timeout`. A source
// out for bad samples is taken back after its samples have been good for
// `holdoff` without a break. A source out only because its samples stopped
// (a tracker occlusion, a cable out), with no bad sample since, is taken
// back at its first good sample: nothing it said was wrong, and each
// returning sample has passed the innovation test like any other (issue 11:
// the tracker's 0.5 s hold-off after a 1.5 s occlusion let the coasting
// sigma grow from 0.25 to 0.49 m while the error was 0.04-0.11 m, and the
// failsafe landed on "position degraded"). The first good sample of a
// source that was never seen is taken at once (there is nothing yet to wait
// for). The score is an exponentially weighted
// fraction of good samples, for the operator's display and the log.
#include "estimation/fusion/fusion_types.hpp"

namespace estimation::fusion {

struct HealthConfig {
  TimeNs timeout = 500'000'000;
  TimeNs holdoff = 1'000'000'000;
  int bad_to_drop = 3;
  double score_weight = 0.1;  // weight of the newest sample in the score
  double gate = 16.27;        // NIS gate (chi-square; 16.27: 3 dof at 99.9 %)
};

class SourceHealth {
 public:
  SourceHealth() = default;
  SourceHealth(const HealthConfig& config, bool enabled);

  // A sample the source marked as no measurement. Never fused.
  void on_invalid(TimeNs t, std::uint8_t detail);
  // A measurement and its innovation test. Returns whether to fuse it
  // (the source is in use and the sample passed).
  bool on_tested(TimeNs t, double nis, bool passed);
  // Forces the source in (a re-anchoring on it).
  void force_active(TimeNs t);
  // A sample that is neither good nor bad (an odometer's first output, which
  // starts a chain of increments): it only counts as a sign of life.
  void on_unjudged(TimeNs t);
  // Whether a sample that passes its test would be fused now.
  bool would_fuse() const noexcept { return status_.active || status_.reason == OutReason::never_seen; }
  // The fused sample was applied at t.
  void on_used(TimeNs t);
  // Takes the source out when its samples stopped.
  void check_timeout(TimeNs now);

  // Would a sample judged `passed` be fused now (without recording it)?
  bool active() const noexcept { return status_.active; }
  const HealthConfig& config() const noexcept { return config_; }
  const SourceStatus& status() const noexcept { return status_; }

 private:
  void good(TimeNs t);
  void bad(TimeNs t, OutReason why, std::uint8_t detail);
  void take_out(OutReason why, std::uint8_t detail);

  HealthConfig config_;
  SourceStatus status_;
  int bad_in_a_row_ = 0;
  TimeNs good_since_ = -1;  // start of the present run of good samples (-1: none)
  // Out, and a bad sample (or a drop for bad samples) since it went out: the
  // way back is through the hold-off. False while out only by the timeout.
  bool on_probation_ = false;
};

}  // namespace estimation::fusion
