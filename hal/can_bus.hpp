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

#include "hal/kit/result.hpp"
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

// Failures are hal::kit::Error (hal/kit/result.hpp) with these codes; when a
// system call failed, its errno is in the message (and in the backend's
// last_errno()):
//   unavailable          the kernel has no CAN (EAFNOSUPPORT, no raw CAN protocol),
//                        or the interface is down or vanished (ENETDOWN, ENXIO, ENODEV after open)
//   not_found            no interface of that name (ENODEV on open)
//   failed_precondition  a call on a closed bus
//   timeout              send(): the transmit queue stayed full within the timeout
//   invalid_argument     len > 8, an id out of range, more than kMaxFilters filters
//   io                   EPERM / EACCES and any other system error
// "Nothing received within the timeout" is the normal outcome of a receive
// loop, so receive() gives it as a value (false), not as an Error: a loop
// that polls an idle bus costs what it did with a one-byte error enum.
class CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 16;

  virtual ~CanBus() = default;
  // Opens the named interface ("can0"). Reopening an open bus closes it first.
  virtual kit::Status open(std::string_view interface_name) = 0;
  virtual void close() noexcept = 0;
  virtual bool is_open() const noexcept = 0;
  // Replaces the receive filters (at most kMaxFilters; empty: accept all).
  virtual kit::Status set_filters(std::span<const CanFilter> filters) = 0;
  // Queues one frame; waits up to timeout for room in the transmit queue.
  virtual kit::Status send(const CanFrame& frame, TimeNs timeout) = 0;
  // Waits up to timeout (0: just look) for one frame that passes the filters:
  // true with the frame in out, false when none came within the timeout.
  virtual kit::Result<bool> receive(CanFrame& out, TimeNs timeout) = 0;
};

}  // namespace hal
