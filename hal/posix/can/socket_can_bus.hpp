#pragma once
// hal::CanBus over a SocketCAN raw socket (PF_CAN, SOCK_RAW, CAN_RAW):
// - open: socket, SIOCGIFINDEX for the name, bind to that interface; the
//   socket is non-blocking and every wait is a poll() with the timeout;
// - filters: CAN_RAW_FILTER (can_filter with CAN_EFF_FLAG in id and mask so
//   standard and extended frames are kept apart);
// - timestamps: SIOCGSTAMPNS after each read (the kernel's receive time on the
//   realtime clock), moved onto the monotonic clock;
// - error frames are not requested (no CAN_RAW_ERR_FILTER) and are never returned.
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

  CanError open(std::string_view interface_name) override;
  void close() noexcept override;
  bool is_open() const noexcept override { return fd_ >= 0; }
  CanError set_filters(std::span<const CanFilter> filters) override;
  CanError send(const CanFrame& frame, TimeNs timeout) override;
  CanError receive(CanFrame& out, TimeNs timeout) override;

  // errno of the last failed system call (for the report of a driver).
  int last_errno() const noexcept { return last_errno_; }
  const std::string& interface_name() const noexcept { return name_; }

 private:
  CanError fail(int err) noexcept;
  CanError wait(short events, TimeNs timeout) noexcept;

  CanSyscalls& sys_;
  int fd_ = -1;
  int last_errno_ = 0;
  std::string name_;
};

}  // namespace hal::posix
