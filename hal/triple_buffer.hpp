#pragma once
// Latest-value triple buffer: how the estimation loop publishes "the current
// state" to the control loop. One writer and one reader, both wait-free; the
// reader always gets a whole value (never a torn mix of two writes) and never
// waits for the writer, even when it preempts it on a single core (unlike a
// seqlock, which livelocks there).
//
// Three slots: the writer owns one ("back"), the reader owns one ("front") and
// the third ("middle") is exchanged atomically, with a flag saying whether it
// holds a value the reader has not yet seen.
#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace hal {

template <typename T>
class TripleBuffer {
  static_assert(std::is_default_constructible_v<T> && std::is_copy_assignable_v<T>);
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free);

  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;

 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) { slots_.fill(initial); }
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // Writer: the slot to fill in place, then publish().
  T& back() noexcept { return slots_[back_]; }
  void publish() noexcept {
    const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndexMask;
    writes_.fetch_add(1, std::memory_order_relaxed);
  }
  void write(const T& value) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    back() = value;
    publish();
  }

  // Reader: takes the newest published value if there is one, and returns the
  // reader's slot (the newest value, or the previous one if nothing new).
  // The reference stays valid until the next read().
  const T& read() noexcept {
    if (middle_.load(std::memory_order_relaxed) & kFresh) {
      const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = old & kIndexMask;
    }
    return slots_[front_];
  }
  // Reader: whether a value newer than the last read() is waiting.
  bool has_new() const noexcept { return (middle_.load(std::memory_order_acquire) & kFresh) != 0; }
  std::uint64_t writes() const noexcept { return writes_.load(std::memory_order_relaxed); }

 private:
  std::array<T, 3> slots_{};
  alignas(64) std::uint8_t back_ = 0;       // writer-owned
  alignas(64) std::atomic<std::uint8_t> middle_{1};
  alignas(8) std::atomic<std::uint64_t> writes_{0};
  alignas(64) std::uint8_t front_ = 2;      // reader-owned
};

}  // namespace hal
