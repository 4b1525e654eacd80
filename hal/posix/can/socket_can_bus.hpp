#pragma once
// hal::CanBus over a SocketCAN raw socket (PF_CAN, SOCK_RAW, CAN_RAW):
// - open: socket, SIOCGIFINDEX for the name, bind to that interface; the
//   socket is non-blocking and every wait is a poll() with the timeout;
// - filters: CAN_RAW_FILTER (can_filter with CAN_EFF_FLAG in id and mask so
//   standard and extended frames are kept apart);
// - timestamps: SIOCGSTAMPNS after each read (the kernel's receive time on the
//   realtime clock), moved onto the monotonic clock;
// - error frames are not requested (no CAN_RAW_ERR_FILTER) and are never returned;
// - errors name the interface and the failed call with its errno text
//   ("can0: bind: Network is down"); last_errno() keeps the number.
#include <string>

#include "hal/can_bus.hpp"
#include "hal/posix/can/can_syscalls.hpp"

namespace hal::posix {

class SocketCanBus final : public CanBus {
 public:
  explicit SocketCanBus(CanSyscalls& sys = system_can_syscalls()) noexcept : sys_(sys) {}
  ~SocketCanBus() override { close(); }
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  kit::Status open(std::string_view interface_name) override;
  void close() noexcept override;
  bool is_open() const noexcept override { return fd_ >= 0; }
  kit::Status set_filters(std::span<const CanFilter> filters) override;
  kit::Status send(const CanFrame& frame, TimeNs timeout) override;
  kit::Result<bool> receive(CanFrame& out, TimeNs timeout) override;

  // errno of the last failed system call (for the report of a driver).
  int last_errno() const noexcept { return last_errno_; }
  const std::string& interface_name() const noexcept { return name_; }

 private:
  // The error of a failed system call `what` (its errno kept in last_errno_).
  kit::Error fail(const char* what, int err) noexcept;
  kit::Error error(kit::Errc code, const char* reason) const noexcept;
  // true: ready; false: the timeout passed (or a signal came).
  kit::Result<bool> wait(short events, TimeNs timeout) noexcept;

  CanSyscalls& sys_;
  int fd_ = -1;
  int last_errno_ = 0;
  std::string name_;
};

}  // namespace hal::posix
