#pragma once
// One counters snapshot for every driver, and the plumbing each driver used to
// copy: a fixed array of atomic counters indexed by a reason enum, the codec's
// error counts mirrored into atomics, and a message rate.
//
// DriverStatus is plain data with fixed arrays (no allocation): a driver fills
// it from its atomics in driver_status(), safe from any thread, so the image's
// status line (and later the ground link) prints every driver the same way
// with format_status(). Each driver keeps its own richer status() as well.
//
// Names are the reasons' to_string() texts: static strings, never owned here.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string_view>

#include "hal/time.hpp"

namespace drivers {

struct NamedCount {
  std::string_view name;
  std::uint64_t count = 0;
};

struct DriverStatus {
  static constexpr std::size_t kMaxReasons = 24;

  std::string_view driver;  // "urg", "asctec", "dronecan", "ueye"
  std::string_view state;   // the driver's own state name ("streaming", "alive", ...)
  bool connected = false;   // talking to the device now
  std::uint32_t connects = 0;
  std::uint64_t published = 0;        // messages / frames handed to consumers
  hal::TimeNs last_message_ns = 0;    // stamp of the newest one, 0 = none yet
  double rate_hz = 0.0;               // published per second over the last window
  int last_errno = 0;                 // errno of the newest failed system call on the device, 0 = none
  std::array<NamedCount, kMaxReasons> faults{};        // every fault reason, zero or not
  std::size_t fault_count = 0;
  std::array<NamedCount, kMaxReasons> codec_errors{};  // every codec rejection reason
  std::size_t codec_error_count = 0;

  std::uint64_t total_faults() const noexcept {
    std::uint64_t n = 0;
    for (std::size_t i = 0; i < fault_count; ++i) n += faults[i].count;
    return n;
  }
  std::uint64_t total_codec_errors() const noexcept {
    std::uint64_t n = 0;
    for (std::size_t i = 0; i < codec_error_count; ++i) n += codec_errors[i].count;
    return n;
  }
  // The count of the reason called name (0 when there is none).
  std::uint64_t fault(std::string_view name) const noexcept {
    for (std::size_t i = 0; i < fault_count; ++i)
      if (faults[i].name == name) return faults[i].count;
    return 0;
  }
  std::uint64_t codec_error(std::string_view name) const noexcept {
    for (std::size_t i = 0; i < codec_error_count; ++i)
      if (codec_errors[i].name == name) return codec_errors[i].count;
    return 0;
  }
};

// A driver's own 64-bit counter under a name, for drivers that count in
// named atomics rather than by a reason enum (dronecan, ueye).
struct NamedCounter {
  std::string_view name;
  const std::atomic<std::uint64_t>* counter = nullptr;
};

// Appends each (name, current count) to a snapshot's list.
template <std::size_t N>
void fill_counts(std::array<NamedCount, DriverStatus::kMaxReasons>& out, std::size_t& out_count,
                 const NamedCounter (&in)[N]) noexcept {
  static_assert(N <= DriverStatus::kMaxReasons, "more counters than a DriverStatus holds");
  for (std::size_t i = 0; i < N && out_count < DriverStatus::kMaxReasons; ++i) {
    out[out_count++] = NamedCount{in[i].name, in[i].counter->load(std::memory_order_relaxed)};
  }
}

// One line: "urg streaming up connects 1 published 412 (10.0/s) faults 2 [scan stall 1, ring full 1]
// codec 1 [bad data sum 1]"; only non-zero reasons are listed. Returns the
// length written (truncated to capacity - 1, always terminated). No allocation.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-truncation"  // truncating is the documented behaviour
#endif
inline std::size_t format_status(const DriverStatus& s, char* out, std::size_t capacity) noexcept {
  if (capacity == 0) return 0;
  std::size_t n = 0;
  auto put = [&](int w) {
    if (w > 0) n += static_cast<std::size_t>(w);
    if (n >= capacity) n = capacity - 1;
  };
  auto list = [&](const char* title, const std::array<NamedCount, DriverStatus::kMaxReasons>& a, std::size_t count,
                  std::uint64_t total) {
    put(std::snprintf(out + n, capacity - n, " %s %llu", title, static_cast<unsigned long long>(total)));
    if (total == 0) return;
    bool first = true;
    for (std::size_t i = 0; i < count; ++i) {
      if (a[i].count == 0) continue;
      put(std::snprintf(out + n, capacity - n, "%s%.*s %llu", first ? " [" : ", ", static_cast<int>(a[i].name.size()),
                        a[i].name.data(), static_cast<unsigned long long>(a[i].count)));
      first = false;
    }
    put(std::snprintf(out + n, capacity - n, "]"));
  };
  put(std::snprintf(out, capacity, "%.*s %.*s %s connects %u published %llu (%.1f/s)",
                    static_cast<int>(s.driver.size()), s.driver.data(), static_cast<int>(s.state.size()),
                    s.state.data(), s.connected ? "up" : "down", s.connects,
                    static_cast<unsigned long long>(s.published), s.rate_hz));
  list("faults", s.faults, s.fault_count, s.total_faults());
  list("codec", s.codec_errors, s.codec_error_count, s.total_codec_errors());
  return n;
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// Counters indexed by a reason enum (E with a `count` member, or N given),
// written by the driver's thread, read from any thread.
template <typename E, std::size_t N = static_cast<std::size_t>(E::count)>
class ReasonCounters {
 public:
  static_assert(N <= DriverStatus::kMaxReasons, "more reasons than a DriverStatus holds");
  static constexpr std::size_t kSize = N;

  void count(E e, std::uint32_t n = 1) noexcept {
    counts_[static_cast<std::size_t>(e)].fetch_add(n, std::memory_order_relaxed);
  }
  std::uint32_t operator[](E e) const noexcept { return counts_[static_cast<std::size_t>(e)].load(std::memory_order_relaxed); }
  // Mirrors a codec's own (single-threaded) counters: one store per reason.
  void mirror(const std::array<std::uint64_t, N>& from) noexcept {
    for (std::size_t i = 0; i < N; ++i) counts_[i].store(static_cast<std::uint32_t>(from[i]), std::memory_order_relaxed);
  }
  std::array<std::uint32_t, N> snapshot() const noexcept {
    std::array<std::uint32_t, N> s{};
    for (std::size_t i = 0; i < N; ++i) s[i] = counts_[i].load(std::memory_order_relaxed);
    return s;
  }
  // Writes every reason's (name, count) into a snapshot's list.
  template <typename Name>
  void fill(std::array<NamedCount, DriverStatus::kMaxReasons>& out, std::size_t& out_count, Name name_of) const noexcept {
    for (std::size_t i = 0; i < N; ++i) {
      out[i] = NamedCount{std::string_view(name_of(static_cast<E>(i))), counts_[i].load(std::memory_order_relaxed)};
    }
    out_count = N;
  }

 private:
  std::array<std::atomic<std::uint32_t>, N> counts_{};
};

// Messages per second over windows of `window` of the driver's clock: updated
// by the driver's thread with its running total, read from any thread.
class RateMeter {
 public:
  explicit RateMeter(hal::TimeNs window = hal::kNsPerS) noexcept : window_(window) {}
  void update(hal::TimeNs now, std::uint64_t total) noexcept {
    if (!started_) {
      started_ = true;
      window_start_ = now;
      total_at_start_ = total;
      return;
    }
    const hal::TimeNs elapsed = now - window_start_;
    if (elapsed < window_) return;
    rate_.store(static_cast<float>(static_cast<double>(total - total_at_start_) * 1e9 / static_cast<double>(elapsed)),
                std::memory_order_relaxed);
    window_start_ = now;
    total_at_start_ = total;
  }
  void reset() noexcept {
    started_ = false;
    rate_.store(0.0f, std::memory_order_relaxed);
  }
  double rate_hz() const noexcept { return static_cast<double>(rate_.load(std::memory_order_relaxed)); }

 private:
  hal::TimeNs window_;
  bool started_ = false;
  hal::TimeNs window_start_ = 0;
  std::uint64_t total_at_start_ = 0;
  std::atomic<float> rate_{0.0f};
};

}  // namespace drivers
