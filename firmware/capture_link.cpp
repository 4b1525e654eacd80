#include "firmware/capture_link.hpp"

#include <time.h>

namespace firmware {

namespace cat = payload::catalog;
namespace ef = estimation::fusion;

hal::kit::Result<std::unique_ptr<CaptureLink>> CaptureLink::open(const CaptureLinkConfig& config) {
  cat::CaptureRecord probe;
  if (!probe.mission.assign(config.mission)) {
    return hal::kit::Error(hal::kit::Errc::invalid_argument, "catalog", 0,
                           "the mission name does not fit a capture's record (63 characters at most)");
  }
  if (!probe.camera.assign(config.camera)) {
    return hal::kit::Error(hal::kit::Errc::invalid_argument, "catalog", 0, "the camera name is too long");
  }
  auto catalog = cat::ImageCatalog::open(config.folder, cat::OpenMode::write, config.catalog);
  if (!catalog) return catalog.error();
  return std::unique_ptr<CaptureLink>(new CaptureLink(config, std::move(*catalog)));
}

CaptureLink::CaptureLink(const CaptureLinkConfig& config, std::unique_ptr<cat::ImageCatalog> catalog)
    : config_(config), catalog_(std::move(catalog)), worker_(*catalog_, config.worker) {
  (void)record_.mission.assign(config_.mission);
  (void)record_.camera.assign(config_.camera);
}

CaptureLink::~CaptureLink() { stop(); }

void CaptureLink::start() { worker_.start(); }
void CaptureLink::stop() { worker_.stop(); }

void CaptureLink::on_control(hal::TimeNs now, std::uint32_t captures_requested, int waypoint) noexcept {
  if (captures_requested < last_count_) last_count_ = 0;  // a new flight counts from 0
  for (; last_count_ < captures_requested; ++last_count_) {
    requests_count_.fetch_add(1, std::memory_order_relaxed);
    if (!requests_.try_push(CaptureRequest{now, waypoint})) requests_dropped_.fetch_add(1, std::memory_order_relaxed);
  }
}

void CaptureLink::on_estimate(const ef::FusedEstimate& e) noexcept {
  cat::PoseSample s;
  s.t = e.t;
  s.position = e.position;
  s.roll = e.roll;
  s.pitch = e.pitch;
  s.yaw = e.yaw;
  // (x, y, z, yaw) are rows and columns 0, 1, 2, 6 of the fusion's covariance.
  constexpr int kIndex[4] = {0, 1, 2, 6};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) s.covariance(r, c) = e.covariance(kIndex[r], kIndex[c]);
  }
  s.position_valid = e.position_valid;
  for (int i = 0; i < ef::kSourceCount; ++i) {
    if (e.sources[static_cast<std::size_t>(i)].active) s.sources |= 1u << static_cast<unsigned>(i);
  }
  if (!poses_.try_push(s)) poses_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void CaptureLink::drain() noexcept {
  cat::PoseSample s;
  while (poses_.try_pop(s)) (void)history_.add(s);
  if (!pending_) {
    CaptureRequest r;
    if (requests_.try_pop(r)) pending_ = r;
  }
}

void CaptureLink::poll(hal::TimeNs now) noexcept {
  drain();
  // Frames stopped (the camera is down): give the request up and take the next.
  while (pending_ && now - pending_->t > config_.frame_timeout) {
    no_frame_.fetch_add(1, std::memory_order_relaxed);
    pending_.reset();
    drain();
  }
}

bool CaptureLink::on_frame(const drivers::ueye::FrameView& f, hal::TimeNs now) noexcept {
  poll(now);
  if (!pending_ || f.time < pending_->t) return true;  // nothing asked, or exposed before the request
  cat::PoseSample pose;
  switch (history_.at(f.time, pose)) {
    case cat::PoseLookup::found: break;
    case cat::PoseLookup::not_yet:
    case cat::PoseLookup::empty:
      if (now - f.time <= config_.pose_wait) return false;  // the estimate for its time comes shortly
      [[fallthrough]];
    case cat::PoseLookup::too_old:
      no_pose_.fetch_add(1, std::memory_order_relaxed);
      pending_.reset();
      return true;
  }
  cat::CaptureRecord& r = record_;
  r.t = f.time;
  r.wall_ns = 0;
  if (config_.wall_clock) {
    timespec ts{};
    if (::clock_gettime(CLOCK_REALTIME, &ts) == 0) {
      // The exposure's UTC: now's, moved back by the frame's age on the monotonic clock.
      r.wall_ns = static_cast<std::int64_t>(ts.tv_sec) * hal::kNsPerS + ts.tv_nsec - (now - f.time);
    }
  }
  r.position = pose.position;
  r.roll = pose.roll;
  r.pitch = pose.pitch;
  r.yaw = pose.yaw;
  r.covariance = pose.covariance;
  r.position_valid = pose.position_valid;
  // The sources' names, comma separated (at most 6 short names: fits 95 characters).
  char text[96];
  std::size_t n = 0;
  for (int i = 0; i < ef::kSourceCount; ++i) {
    if ((pose.sources & (1u << static_cast<unsigned>(i))) == 0) continue;
    const char* name = ef::to_string(static_cast<ef::Source>(i));
    if (n > 0 && n + 1 < sizeof text) text[n++] = ',';
    for (; *name != '\0' && n + 1 < sizeof text; ++name) text[n++] = *name;
  }
  (void)r.sources.assign(std::string_view(text, n));
  r.exposure_ns = f.exposure;
  r.gain = f.gain;
  r.sequence = f.sequence;
  r.item = pending_->item;
  pending_.reset();
  tagged_.fetch_add(1, std::memory_order_relaxed);
  (void)worker_.try_enqueue(r, cat::GreyImageView{f.data, f.width, f.height, f.stride});  // a drop is counted there
  return true;
}

CaptureLinkCounters CaptureLink::counters() const noexcept {
  CaptureLinkCounters c;
  c.requests = requests_count_.load(std::memory_order_relaxed);
  c.requests_dropped = requests_dropped_.load(std::memory_order_relaxed);
  c.tagged = tagged_.load(std::memory_order_relaxed);
  c.no_frame = no_frame_.load(std::memory_order_relaxed);
  c.no_pose = no_pose_.load(std::memory_order_relaxed);
  c.poses_dropped = poses_dropped_.load(std::memory_order_relaxed);
  c.worker = worker_.counters();
  return c;
}

std::string CaptureLink::status_line() const {
  const CaptureLinkCounters c = counters();
  return "capture requests " + std::to_string(c.requests) + " tagged " + std::to_string(c.tagged) + " no-frame " +
         std::to_string(c.no_frame) + " no-pose " + std::to_string(c.no_pose) + " dropped-requests " +
         std::to_string(c.requests_dropped) + " into " + catalog_->folder() + "; " + worker_.status_line();
}

}  // namespace firmware
