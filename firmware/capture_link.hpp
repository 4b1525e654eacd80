#pragma once
// The capture path of the flight image (issue 14): the mission executive's
// capture requests, the camera's frames and the fusion's poses meet here and
// go, as one pose-tagged capture each, into the image catalog's worker
// (payload/catalog).
//
//   control loop     on_control(): a new capture request (the executive's
//                    count went up) -> a ring to the camera thread
//   estimation loop  on_estimate(): each published estimate (pose, the
//                    covariance of x y z yaw, the sources in use) -> a ring
//                    to the camera thread
//   camera thread    on_frame(): the first frame exposed at or after the
//                    request is tagged with the pose at its exposure time
//                    (PoseHistory) and copied into a worker's slot
//   capture worker   its own thread: the image file and the row (fsyncs)
//
// None of the three calls allocates, locks or waits (the rings are SPSC, the
// worker's try_enqueue copies into a slot made at construction):
// tests/firmware/capture_link_test.cpp counts it. What cannot be captured is
// counted, never waited for: a request ring full (requests_dropped), no
// frame within frame_timeout of the request (no_frame), no pose at the
// frame's time within pose_wait (no_pose), and the worker's own drops and
// refusals (a full disk: refused_no_space; the flight goes on).
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "drivers/ueye/ueye_camera.hpp"
#include "estimation/fusion/fusion_types.hpp"
#include "hal/kit/result.hpp"
#include "hal/spsc_ring.hpp"
#include "payload/catalog/capture_worker.hpp"
#include "payload/catalog/image_catalog.hpp"
#include "payload/catalog/pose_history.hpp"

namespace firmware {

struct CaptureLinkConfig {
  std::string folder;           // the catalog (made when missing)
  std::string mission;          // the name every capture of this run is tagged with
  std::string camera = "down";  // which camera the frames come from
  bool wall_clock = true;       // tag UTC (CLOCK_REALTIME); false in the simulation (deterministic)
  hal::TimeNs frame_timeout = hal::kNsPerS;      // a request with no frame by then is given up
  hal::TimeNs pose_wait = 200 * hal::kNsPerMs;   // a frame waits at most this for its pose
  payload::catalog::CaptureWorkerConfig worker;  // slots and their size (the camera's frame)
  payload::catalog::CatalogOptions catalog;
};

struct CaptureLinkCounters {
  std::uint64_t requests = 0;          // capture requests of the executive
  std::uint64_t requests_dropped = 0;  // the ring to the camera thread was full
  std::uint64_t tagged = 0;            // frames tagged and handed to the worker (accepted or dropped there)
  std::uint64_t no_frame = 0;          // no frame came within frame_timeout of the request
  std::uint64_t no_pose = 0;           // no pose at the frame's exposure time
  std::uint64_t poses_dropped = 0;     // the pose ring was full (the camera thread fell behind)
  payload::catalog::CaptureCounters worker;
};

// A capture request on its way from the control loop to the camera thread.
struct CaptureRequest {
  hal::TimeNs t = 0;
  std::int32_t item = -1;  // the waypoint that asked
};

class CaptureLink {
 public:
  // Opens the catalog for writing (refused: a second writer, a folder that cannot be made).
  static hal::kit::Result<std::unique_ptr<CaptureLink>> open(const CaptureLinkConfig& config);
  ~CaptureLink();
  CaptureLink(const CaptureLink&) = delete;
  CaptureLink& operator=(const CaptureLink&) = delete;

  // The worker's thread (from a normal thread: it inherits the scheduling).
  void start();
  // Writes what is queued, then joins.
  void stop();

  // Control thread: the executive's running count of capture requests and
  // the waypoint it is at. A count lower than the last (a new flight) restarts.
  void on_control(hal::TimeNs now, std::uint32_t captures_requested, int waypoint) noexcept;
  // Estimation thread: each published estimate.
  void on_estimate(const estimation::fusion::FusedEstimate& e) noexcept;
  // Camera thread, every step: the poses and requests that came, a request
  // with no frame given up.
  void poll(hal::TimeNs now) noexcept;
  // Camera thread, each frame: true when done with it; false when the frame
  // is the one to capture but its pose has not come yet (offer it again).
  bool on_frame(const drivers::ueye::FrameView& frame, hal::TimeNs now) noexcept;

  // One thread (the ground link's): each capture the worker stored, once (CaptureWorker::pop_stored).
  bool pop_stored(payload::catalog::StoredCapture& out) noexcept { return worker_.pop_stored(out); }

  CaptureLinkCounters counters() const noexcept;
  // "capture: requests N tagged N no-frame N no-pose N; captures: N stored, ..." (allocates: status readers only).
  std::string status_line() const;
  payload::catalog::ImageCatalog& catalog() noexcept { return *catalog_; }
  const CaptureLinkConfig& config() const noexcept { return config_; }

 private:
  CaptureLink(const CaptureLinkConfig& config, std::unique_ptr<payload::catalog::ImageCatalog> catalog);
  void drain() noexcept;

  CaptureLinkConfig config_;
  std::unique_ptr<payload::catalog::ImageCatalog> catalog_;
  payload::catalog::CaptureWorker worker_;
  payload::catalog::CaptureRecord record_;  // the camera thread's, filled per capture
  hal::SpscRing<CaptureRequest> requests_{16};
  hal::SpscRing<payload::catalog::PoseSample> poses_{64};
  payload::catalog::PoseHistory history_;
  std::optional<CaptureRequest> pending_;  // camera thread: the request waiting for its frame
  std::uint32_t last_count_ = 0;    // control thread
  alignas(8) std::atomic<std::uint64_t> requests_count_{0};
  alignas(8) std::atomic<std::uint64_t> requests_dropped_{0};
  alignas(8) std::atomic<std::uint64_t> tagged_{0};
  alignas(8) std::atomic<std::uint64_t> no_frame_{0};
  alignas(8) std::atomic<std::uint64_t> no_pose_{0};
  alignas(8) std::atomic<std::uint64_t> poses_dropped_{0};
};

}  // namespace firmware
