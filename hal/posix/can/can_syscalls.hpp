#pragma once
// The system calls the SocketCAN backend makes, behind one interface, so the
// backend can be tested against a fake kernel on machines without CAN (this
// build machine's kernel has none). Each call has the system call's contract:
// it returns -1 and sets errno on failure.
#include <poll.h>
#include <sys/socket.h>
#include <sys/types.h>

#include "hal/time.hpp"

namespace hal::posix {

class CanSyscalls {
 public:
  virtual ~CanSyscalls() = default;
  virtual int socket(int domain, int type, int protocol) = 0;
  virtual int bind(int fd, const sockaddr* addr, socklen_t len) = 0;
  virtual int setsockopt(int fd, int level, int name, const void* value, socklen_t len) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual ssize_t read(int fd, void* buf, size_t n) = 0;
  virtual ssize_t write(int fd, const void* buf, size_t n) = 0;
  virtual int poll(pollfd* fds, nfds_t n, int timeout_ms) = 0;
  virtual int close(int fd) = 0;
  // clock_gettime(CLOCK_REALTIME) and (CLOCK_MONOTONIC): the kernel stamps CAN
  // frames on the realtime clock; the backend moves them to the monotonic one.
  virtual TimeNs realtime_now() = 0;
  virtual TimeNs monotonic_now() = 0;
};

// The real kernel.
CanSyscalls& system_can_syscalls() noexcept;

}  // namespace hal::posix
