#include "estimation/loop/laser_odometry_worker.hpp"

#include "estimation/loop/estimation_loop.hpp"

namespace estimation::loop {

LaserOdometryWorker::LaserOdometryWorker(const fusion::FusionConfig& config,
                                         hal::SpscRing<msg::LaserScan>& scans,
                                         hal::SpscRing<fusion::OdometryInput>& laser_out,
                                         hal::SpscRing<fusion::HeightInput>& height_out)
    : front_(config), scans_(scans), laser_out_(laser_out), height_out_(height_out) {}

void LaserOdometryWorker::take_attitude() {
  fusion::AttitudeInput a;
  while (attitude_in_.try_pop(a)) {
    if (count_ < kHistory) {
      history_[(head_ + count_) % kHistory] = a;
      ++count_;
    } else {
      history_[head_] = a;
      head_ = (head_ + 1) % kHistory;
    }
  }
}

// The latest attitude at or before t (the oldest kept if all are newer).
bool LaserOdometryWorker::attitude_at(TimeNs t, fusion::AttitudeInput& out) const {
  if (count_ == 0) return false;
  for (std::size_t i = count_; i-- > 0;) {
    if (history(i).t <= t) {
      out = history(i);
      return true;
    }
  }
  out = history(0);
  return true;
}

void LaserOdometryWorker::process_pending(const fusion::AttitudeInput& a) {
  have_pending_ = false;
  if (!fusion::well_formed(pending_)) {
    ++counters_.invalid_scans;
    return;
  }
  const fusion::LaserOutputs& o = front_.process(pending_, a.roll, a.pitch);
  ++counters_.processed;
  // The height first: the fusion takes them in this order at equal times.
  if (o.has_height && !height_out_.try_push(o.height)) ++counters_.output_full;
  if (o.has_odometry) {
    if (o.odometry.valid) ++counters_.valid;
    if (!laser_out_.try_push(o.odometry)) ++counters_.output_full;
  }
}

int LaserOdometryWorker::process_ready() {
  take_attitude();
  int done = 0;
  for (;;) {
    if (!have_pending_) {
      const msg::LaserScan* s = scans_.front();
      if (s == nullptr) break;
      to_fusion(*s, pending_);
      scans_.pop_front();
      have_pending_ = true;
      ++counters_.scans;
    }
    fusion::AttitudeInput a;
    const bool have = attitude_at(pending_.t, a);
    const bool arrived = count_ > 0 && history(count_ - 1).t >= pending_.t;
    if (!arrived) {
      // Wait for the attitude of the scan's time, but not past the next scan.
      if (scans_.front() == nullptr) {
        ++counters_.waited;
        break;
      }
      ++counters_.stale_attitude;
      if (!have) a = fusion::AttitudeInput{};  // no attitude at all yet: level, as the fusion assumed
    }
    process_pending(a);
    ++done;
  }
  return done;
}

}  // namespace estimation::loop
