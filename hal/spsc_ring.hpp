#pragma once
// Single-producer single-consumer ring of fixed capacity: how a driver thread
// hands samples to the estimation loop. Wait-free on both sides; memory is
// allocated once, at construction.
//
// Exactly one thread may call try_push() and exactly one (other) thread
// try_pop()/front(). A full ring refuses the push and counts it, so a slow
// consumer costs the newest samples, never a block of the producer.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>

namespace hal {

// One cache line on both the host and the Atom.
inline constexpr std::size_t kCacheLine = 64;

template <typename T>
class SpscRing {
  static_assert(std::is_default_constructible_v<T> && std::is_copy_assignable_v<T>,
                "SpscRing slots are constructed once and assigned afterwards");
  static_assert(std::atomic<std::size_t>::is_always_lock_free, "ring indices must be lock-free atomics");
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "the drop counter must be a lock-free atomic");

 public:
  // capacity must be a power of two (so the free-running indices wrap cleanly).
  explicit SpscRing(std::size_t capacity) : mask_(capacity - 1), slots_(std::make_unique<T[]>(capacity)) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0) {
      throw std::invalid_argument("SpscRing capacity must be a power of two >= 2");
    }
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const noexcept { return mask_ + 1; }

  // Producer. Returns false (and counts a drop) when the ring is full.
  bool try_push(const T& value) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ > mask_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ > mask_) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer. Returns false when the ring is empty.
  bool try_pop(T& out) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    const T* item = front();
    if (item == nullptr) return false;
    out = *item;
    pop_front();
    return true;
  }

  // Consumer: the oldest item without removing it (nullptr when empty), so the
  // consumer can look at a timestamp before deciding to take the sample.
  const T* front() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return nullptr;
    }
    return &slots_[tail & mask_];
  }
  // Consumer: drops the item front() returned. Only valid after a non-null front().
  void pop_front() noexcept { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  // Either side; exact only when the other side is quiet.
  std::size_t size_approx() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  const std::size_t mask_;
  std::unique_ptr<T[]> slots_;
  // Producer-owned line: its index and its cached view of the consumer's.
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_ = 0;
  alignas(8) std::atomic<std::uint64_t> dropped_{0};
  // Consumer-owned line.
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_ = 0;
};

}  // namespace hal
