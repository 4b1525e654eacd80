#pragma once
// The capture worker: stores captures into the image catalog on a thread of
// its own, so that the loops that ask for them (the control loop's capture
// requests, with the camera's latest frame) never wait for a disk.
//
// The loop calls try_enqueue(): it copies the record and the pixels into one
// of a fixed number of slots allocated at construction and returns; no heap,
// no lock, no system call but a sem_post (which never blocks). When every
// slot is taken the capture is dropped and counted (the newest is lost,
// never the loop's time). The worker writes each slot with
// ImageCatalog::store(); a capture the disk has no room for is refused,
// counted, its error kept for the status line, and the worker goes on with
// the next one.
//
// Exactly one thread calls try_enqueue(); start() and stop() belong to the
// thread that owns the worker. The worker's thread inherits the scheduling of
// the thread that calls start(): call it from a normal (SCHED_OTHER) thread,
// never from a real-time loop, so that a slow disk delays only the worker.
#include <semaphore.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hal/kit/result.hpp"
#include "hal/spsc_ring.hpp"
#include "payload/catalog/capture.hpp"
#include "payload/catalog/image_catalog.hpp"

namespace payload::catalog {

struct CaptureWorkerConfig {
  std::uint32_t capacity = 4;  // captures waiting to be written (slots)
  std::uint32_t max_width = 752, max_height = 480;  // the largest frame a slot holds [px]
};

struct CaptureCounters {
  std::uint64_t enqueued = 0;
  std::uint64_t stored = 0;
  std::uint64_t dropped_queue_full = 0;  // every slot was waiting
  std::uint64_t dropped_bad_frame = 0;   // no pixels, or larger than a slot
  std::uint64_t refused_no_space = 0;    // the disk had no room (Errc::unavailable)
  std::uint64_t failed = 0;              // any other error of the store
  std::uint64_t not_reported = 0;        // stored, but the confirmations' ring was full (pop_stored)
};

class CaptureWorker {
 public:
  CaptureWorker(ImageCatalog& catalog, const CaptureWorkerConfig& config);
  ~CaptureWorker();  // stop()
  CaptureWorker(const CaptureWorker&) = delete;
  CaptureWorker& operator=(const CaptureWorker&) = delete;

  void start();
  // Writes what is queued, then joins the thread. No try_enqueue() after it.
  void stop();

  // The producer: false when the capture was dropped (counted).
  bool try_enqueue(const CaptureRecord& record, const GreyImageView& image) noexcept;

  CaptureCounters counters() const noexcept;
  // Captures enqueued and not yet written (or refused).
  std::uint64_t pending() const noexcept;
  // The consumer of the stored captures (one thread, e.g. the ground link's):
  // each stored capture once, in the order stored. When nobody takes them the
  // oldest kConfirmations stay and later ones are counted in
  // CaptureCounters::not_reported (they are stored all the same).
  static constexpr std::size_t kConfirmations = 16;
  bool pop_stored(StoredCapture& out) noexcept { return stored_ring_.try_pop(out); }
  // The last store error, if any (takes a lock: status readers, not loops).
  std::optional<hal::kit::Error> last_error() const;
  // One line for the status output: counts and the last error.
  std::string status_line() const;

 private:
  struct Slot {
    CaptureRecord record;
    std::uint32_t width = 0, height = 0;
    std::unique_ptr<std::uint8_t[]> pixels;
  };
  void run();
  void write_slot(Slot& slot);

  ImageCatalog& catalog_;
  const CaptureWorkerConfig config_;
  std::vector<Slot> slots_;
  hal::SpscRing<std::uint32_t> free_;   // worker -> producer: slots to fill
  hal::SpscRing<std::uint32_t> ready_;  // producer -> worker: slots to write
  hal::SpscRing<StoredCapture> stored_ring_{kConfirmations};  // worker -> the reporter
  StoredCapture confirmation_;  // the worker's, filled per stored capture
  sem_t ready_count_{};
  std::atomic<bool> stopping_{false};
  std::thread thread_;

  alignas(8) std::atomic<std::uint64_t> enqueued_{0};
  alignas(8) std::atomic<std::uint64_t> stored_{0};
  alignas(8) std::atomic<std::uint64_t> dropped_full_{0};
  alignas(8) std::atomic<std::uint64_t> dropped_bad_{0};
  alignas(8) std::atomic<std::uint64_t> refused_no_space_{0};
  alignas(8) std::atomic<std::uint64_t> failed_{0};
  alignas(8) std::atomic<std::uint64_t> done_{0};  // stored + refused + failed
  alignas(8) std::atomic<std::uint64_t> not_reported_{0};

  mutable std::mutex error_mutex_;
  std::optional<hal::kit::Error> last_error_;
};

}  // namespace payload::catalog
