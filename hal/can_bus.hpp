#pragma once
// A CAN bus as the drivers see it: classic CAN frames (up to 8 data bytes),
// 29-bit extended or 11-bit standard ids, receive filters, receive timestamps
// on the monotonic clock, and reads with a timeout. Backends: SocketCAN on the
// vehicle (hal/posix/can/socket_can_bus.hpp) and an in-process virtual bus for
// simulation (hal/sim/emulators/dronecan/virtual_can_bus.hpp).
#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "hal/time.hpp"

namespace hal {

inline constexpr std::uint32_t kCanExtendedIdMask = 0x1FFFFFFFu;
inline constexpr std::uint32_t kCanStandardIdMask = 0x7FFu;

struct CanFrame {
  std::uint32_t id = 0;        // 29 bits if extended, else 11 bits (no flag bits)
  bool extended = true;
  bool remote = false;         // remote transmission request (no data)
  std::uint8_t len = 0;        // 0..8
  std::array<std::uint8_t, 8> data{};
  TimeNs timestamp = 0;        // receive time, monotonic ns (0 on frames to send)

  std::span<const std::uint8_t> payload() const noexcept { return {data.data(), len}; }
};

// Accept a received frame when (frame.id & mask) == (id & mask) and the frame's
// kind (extended or standard) matches. No filters set: accept everything.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = true;
};

inline bool can_filter_accepts(const CanFilter& f, const CanFrame& frame) noexcept {
  return f.extended == frame.extended && ((frame.id ^ f.id) & f.mask) == 0;
}

enum class CanError : std::uint8_t {
  ok = 0,
  not_supported,     // the kernel has no CAN (EAFNOSUPPORT) or no raw CAN protocol
  no_such_interface, // no interface of that name (ENODEV)
  permission,        // EPERM / EACCES
  not_open,          // call on a closed bus
  timeout,           // nothing received (or the transmit queue stayed full) within the timeout
  interface_down,    // the interface exists but is down or vanished (ENETDOWN, ENXIO, ENODEV after open)
  invalid_frame,     // len > 8, id out of range
  too_many_filters,
  io,                // any other system error
};

constexpr std::string_view to_string(CanError e) noexcept {
  switch (e) {
    case CanError::ok: return "ok";
    case CanError::not_supported: return "not_supported";
    case CanError::no_such_interface: return "no_such_interface";
    case CanError::permission: return "permission";
    case CanError::not_open: return "not_open";
    case CanError::timeout: return "timeout";
    case CanError::interface_down: return "interface_down";
    case CanError::invalid_frame: return "invalid_frame";
    case CanError::too_many_filters: return "too_many_filters";
    case CanError::io: return "io";
  }
  return "?";
}

class CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 16;

  virtual ~CanBus() = default;
  // Opens the named interface ("can0"). Reopening an open bus closes it first.
  virtual CanError open(std::string_view interface_name) = 0;
  virtual void close() noexcept = 0;
  virtual bool is_open() const noexcept = 0;
  // Replaces the receive filters (at most kMaxFilters; empty: accept all).
  virtual CanError set_filters(std::span<const CanFilter> filters) = 0;
  // Queues one frame; waits up to timeout for room in the transmit queue.
  virtual CanError send(const CanFrame& frame, TimeNs timeout) = 0;
  // Waits up to timeout (0: just look) for one frame that passes the filters.
  virtual CanError receive(CanFrame& out, TimeNs timeout) = 0;
};

}  // namespace hal
