#pragma once
// A fake of the kernel's CAN layer behind hal::posix::CanSyscalls, following
// the documented SocketCAN behaviour (Documentation/networking/can.rst):
// - socket(PF_CAN, SOCK_RAW, CAN_RAW); EAFNOSUPPORT when CAN is "not built in";
// - SIOCGIFINDEX by name (ENODEV for an unknown one); bind(sockaddr_can);
// - CAN_RAW_FILTER: (id & mask) == (filter.id & mask), any filter matches; a
//   zero-length filter list receives nothing; default: one filter accepting all;
// - write of exactly CAN_MTU bytes; ENETDOWN when the interface is down;
//   ENOBUFS when its transmit queue is full; the frame is looped back to the
//   other sockets bound to the interface (not to the sender);
// - read of a whole can_frame; EAGAIN when empty (non-blocking); a pending
//   socket error (ENETDOWN when the interface goes down, ENODEV when it is
//   removed) is reported once by read and as POLLERR by poll;
// - SIOCGSTAMPNS: the realtime receive stamp of the last frame read (ENOENT if none).
#include <linux/can.h>

#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "hal/posix/can/can_syscalls.hpp"

namespace test_support {

class FakeCanKernel final : public hal::posix::CanSyscalls {
 public:
  // Kernel side, driven by the test.
  void set_can_supported(bool on);
  void add_interface(const std::string& name);  // up
  void set_interface_up(const std::string& name, bool up);
  void remove_interface(const std::string& name);
  void set_tx_queue_full(bool full);
  void set_clocks(hal::TimeNs monotonic, hal::TimeNs realtime_minus_monotonic);
  void advance(hal::TimeNs dt);
  // A frame arriving from the wire, stamped now (realtime).
  void inject(const std::string& ifname, const can_frame& frame);
  std::vector<can_frame> transmitted(const std::string& ifname);
  // What the backend asked for.
  int open_sockets();
  std::vector<can_filter> filters_of_last_socket();
  int last_poll_timeout_ms();

  // CanSyscalls
  int socket(int domain, int type, int protocol) override;
  int bind(int fd, const sockaddr* addr, socklen_t len) override;
  int setsockopt(int fd, int level, int name, const void* value, socklen_t len) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  ssize_t read(int fd, void* buf, size_t n) override;
  ssize_t write(int fd, const void* buf, size_t n) override;
  int poll(pollfd* fds, nfds_t n, int timeout_ms) override;
  int close(int fd) override;
  hal::TimeNs realtime_now() override;
  hal::TimeNs monotonic_now() override;

 private:
  struct Stamped {
    can_frame frame;
    hal::TimeNs realtime;
  };
  struct Socket {
    bool nonblocking = false;
    int ifindex = 0;  // 0: not bound
    std::vector<can_filter> filters{can_filter{0, 0}};
    std::deque<Stamped> rx;
    int pending_error = 0;
    hal::TimeNs last_stamp = -1;
  };
  struct Interface {
    int index;
    bool up = true;
    std::vector<can_frame> tx;
  };
  void deliver_locked(int ifindex, const can_frame& frame, int except_fd);
  Interface* iface_by_index_locked(int index);

  std::mutex mu_;
  std::condition_variable cv_;
  bool supported_ = true;
  bool tx_full_ = false;
  int next_fd_ = 100;
  int next_ifindex_ = 1;
  int last_fd_ = -1;
  int last_poll_timeout_ms_ = -2;
  hal::TimeNs mono_ = 1'000'000'000;
  hal::TimeNs offset_ = 1'700'000'000'000'000'000;
  std::map<std::string, Interface> ifaces_;
  std::map<int, Socket> sockets_;
};

}  // namespace test_support
