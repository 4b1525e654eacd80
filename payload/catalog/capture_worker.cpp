#include "payload/catalog/capture_worker.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "hal/kit/thread_guard.hpp"

namespace payload::catalog {
namespace {

std::size_t ring_capacity(std::uint32_t slots) {
  std::size_t c = 2;
  while (c < slots) c *= 2;
  return c;
}

}  // namespace

CaptureWorker::CaptureWorker(ImageCatalog& catalog, const CaptureWorkerConfig& config)
    : catalog_(catalog), config_(config), free_(ring_capacity(config.capacity)), ready_(ring_capacity(config.capacity)) {
  if (config.capacity == 0 || config.max_width == 0 || config.max_height == 0) {
    throw std::invalid_argument("CaptureWorker: capacity and the slot size must be positive");
  }
  slots_.resize(config.capacity);
  const std::size_t bytes = static_cast<std::size_t>(config.max_width) * config.max_height;
  for (std::uint32_t i = 0; i < config.capacity; ++i) {
    slots_[i].pixels = std::make_unique<std::uint8_t[]>(bytes);
    (void)free_.try_push(i);
  }
  if (::sem_init(&ready_count_, 0, 0) != 0) throw std::runtime_error("CaptureWorker: sem_init failed");
}

CaptureWorker::~CaptureWorker() {
  stop();
  ::sem_destroy(&ready_count_);
}

void CaptureWorker::start() {
  if (thread_.joinable()) return;
  stopping_.store(false, std::memory_order_relaxed);
  // An exception ends the worker's thread, reported by name (hal/kit/thread_guard.hpp); the program stops.
  thread_ = std::thread([this] { hal::kit::run_guarded("capture worker", [this] { run(); }); });
}

void CaptureWorker::stop() {
  if (!thread_.joinable()) return;
  stopping_.store(true, std::memory_order_release);
  ::sem_post(&ready_count_);
  thread_.join();
}

bool CaptureWorker::try_enqueue(const CaptureRecord& record, const GreyImageView& image) noexcept {
  if (image.data == nullptr || image.width == 0 || image.height == 0 || image.stride < image.width ||
      image.width > config_.max_width || image.height > config_.max_height) {
    dropped_bad_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  std::uint32_t index = 0;
  if (!free_.try_pop(index)) {
    dropped_full_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  Slot& slot = slots_[index];
  slot.record = record;
  slot.width = image.width;
  slot.height = image.height;
  for (std::uint32_t row = 0; row < image.height; ++row) {
    std::memcpy(slot.pixels.get() + static_cast<std::size_t>(row) * image.width,
                image.data + static_cast<std::size_t>(row) * image.stride, image.width);
  }
  (void)ready_.try_push(index);  // never full: it holds at most every slot
  enqueued_.fetch_add(1, std::memory_order_relaxed);
  ::sem_post(&ready_count_);
  return true;
}

void CaptureWorker::run() {
  for (;;) {
    if (::sem_wait(&ready_count_) != 0) {
      if (errno == EINTR) continue;
      return;  // EINVAL: the semaphore is gone, nothing sane is left to do
    }
    std::uint32_t index = 0;
    if (!ready_.try_pop(index)) {
      if (stopping_.load(std::memory_order_acquire)) return;
      continue;
    }
    write_slot(slots_[index]);
    (void)free_.try_push(index);
  }
}

void CaptureWorker::write_slot(Slot& slot) {
  const GreyImageView view{slot.pixels.get(), slot.width, slot.height, slot.width};
  const auto id = catalog_.store(slot.record, view);
  if (id.ok()) {
    stored_.fetch_add(1, std::memory_order_relaxed);
    confirmation_.id = id.value();
    confirmation_.record = slot.record;
    if (!stored_ring_.try_push(confirmation_)) not_reported_.fetch_add(1, std::memory_order_relaxed);
  } else {
    if (id.error().code() == hal::kit::Errc::unavailable) {
      refused_no_space_.fetch_add(1, std::memory_order_relaxed);
    } else {
      failed_.fetch_add(1, std::memory_order_relaxed);
    }
    std::lock_guard<std::mutex> lock(error_mutex_);
    last_error_ = id.error();
  }
  done_.fetch_add(1, std::memory_order_release);
}

CaptureCounters CaptureWorker::counters() const noexcept {
  CaptureCounters c;
  c.enqueued = enqueued_.load(std::memory_order_relaxed);
  c.stored = stored_.load(std::memory_order_relaxed);
  c.dropped_queue_full = dropped_full_.load(std::memory_order_relaxed);
  c.dropped_bad_frame = dropped_bad_.load(std::memory_order_relaxed);
  c.refused_no_space = refused_no_space_.load(std::memory_order_relaxed);
  c.failed = failed_.load(std::memory_order_relaxed);
  c.not_reported = not_reported_.load(std::memory_order_relaxed);
  return c;
}

std::uint64_t CaptureWorker::pending() const noexcept {
  const std::uint64_t done = done_.load(std::memory_order_acquire);
  return enqueued_.load(std::memory_order_relaxed) - done;
}

std::optional<hal::kit::Error> CaptureWorker::last_error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return last_error_;
}

std::string CaptureWorker::status_line() const {
  const CaptureCounters c = counters();
  std::string s = "captures: " + std::to_string(c.stored) + " stored, " + std::to_string(pending()) + " pending, " +
                  std::to_string(c.dropped_queue_full) + " dropped (queue full), " + std::to_string(c.dropped_bad_frame) +
                  " dropped (bad frame), " + std::to_string(c.refused_no_space) + " refused (no space), " +
                  std::to_string(c.failed) + " failed";
  if (const auto e = last_error()) s += "; last error: " + e->message();
  return s;
}

}  // namespace payload::catalog
