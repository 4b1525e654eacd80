#pragma once
// The system calls the V4L2 backend makes, behind one interface, so that it
// runs on an emulated device (this build machine's kernel has no V4L2, and
// simulation has no camera). Each call has the system call's contract:
// -1 (MAP_FAILED for mmap) and errno on failure.
#include <poll.h>
#include <sys/types.h>

#include <cstddef>

namespace hal::posix {

class VideoSyscalls {
 public:
  virtual ~VideoSyscalls() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  virtual void* mmap(void* addr, std::size_t length, int prot, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* addr, std::size_t length) = 0;
  virtual int poll(pollfd* fds, nfds_t n, int timeout_ms) = 0;
};

// The real kernel.
VideoSyscalls& system_video_syscalls() noexcept;

}  // namespace hal::posix
