#include "tests/hal/posix/can/fake_can_kernel.hpp"

#include <fcntl.h>
#include <linux/can/raw.h>
#include <linux/sockios.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <time.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace test_support {

namespace {
bool matches(const std::vector<can_filter>& filters, canid_t id) {
  for (const can_filter& f : filters) {
    if ((id & f.can_mask) == (f.can_id & f.can_mask)) return true;
  }
  return false;
}
}  // namespace

void FakeCanKernel::set_can_supported(bool on) {
  std::lock_guard lock(mu_);
  supported_ = on;
}
void FakeCanKernel::add_interface(const std::string& name) {
  std::lock_guard lock(mu_);
  ifaces_.insert_or_assign(name, Interface{next_ifindex_++, true, {}});
}
void FakeCanKernel::set_interface_up(const std::string& name, bool up) {
  std::lock_guard lock(mu_);
  auto it = ifaces_.find(name);
  if (it == ifaces_.end()) return;
  it->second.up = up;
  if (!up) {
    for (auto& [fd, s] : sockets_) {
      if (s.ifindex == it->second.index) s.pending_error = ENETDOWN;
    }
  }
  cv_.notify_all();
}
void FakeCanKernel::remove_interface(const std::string& name) {
  std::lock_guard lock(mu_);
  auto it = ifaces_.find(name);
  if (it == ifaces_.end()) return;
  for (auto& [fd, s] : sockets_) {
    if (s.ifindex == it->second.index) {
      s.pending_error = ENODEV;
      s.ifindex = -1;  // the kernel unbinds the socket
    }
  }
  ifaces_.erase(it);
  cv_.notify_all();
}
void FakeCanKernel::set_tx_queue_full(bool full) {
  std::lock_guard lock(mu_);
  tx_full_ = full;
}
void FakeCanKernel::set_clocks(hal::TimeNs monotonic, hal::TimeNs realtime_minus_monotonic) {
  std::lock_guard lock(mu_);
  mono_ = monotonic;
  offset_ = realtime_minus_monotonic;
}
void FakeCanKernel::advance(hal::TimeNs dt) {
  std::lock_guard lock(mu_);
  mono_ += dt;
}

FakeCanKernel::Interface* FakeCanKernel::iface_by_index_locked(int index) {
  for (auto& [name, i] : ifaces_) {
    if (i.index == index) return &i;
  }
  return nullptr;
}

void FakeCanKernel::deliver_locked(int ifindex, const can_frame& frame, int except_fd) {
  for (auto& [fd, s] : sockets_) {
    if (fd == except_fd || s.ifindex != ifindex) continue;
    if (!matches(s.filters, frame.can_id)) continue;
    s.rx.push_back(Stamped{frame, mono_ + offset_});
  }
  cv_.notify_all();
}

void FakeCanKernel::inject(const std::string& ifname, const can_frame& frame) {
  std::lock_guard lock(mu_);
  auto it = ifaces_.find(ifname);
  if (it == ifaces_.end() || !it->second.up) return;
  deliver_locked(it->second.index, frame, -1);
}

std::vector<can_frame> FakeCanKernel::transmitted(const std::string& ifname) {
  std::lock_guard lock(mu_);
  auto it = ifaces_.find(ifname);
  return it == ifaces_.end() ? std::vector<can_frame>{} : it->second.tx;
}
int FakeCanKernel::open_sockets() {
  std::lock_guard lock(mu_);
  return static_cast<int>(sockets_.size());
}
std::vector<can_filter> FakeCanKernel::filters_of_last_socket() {
  std::lock_guard lock(mu_);
  auto it = sockets_.find(last_fd_);
  return it == sockets_.end() ? std::vector<can_filter>{} : it->second.filters;
}
int FakeCanKernel::last_poll_timeout_ms() {
  std::lock_guard lock(mu_);
  return last_poll_timeout_ms_;
}

int FakeCanKernel::socket(int domain, int type, int protocol) {
  std::lock_guard lock(mu_);
  if (!supported_ || domain != PF_CAN) {
    errno = EAFNOSUPPORT;
    return -1;
  }
  if ((type & ~(SOCK_NONBLOCK | SOCK_CLOEXEC)) != SOCK_RAW || protocol != CAN_RAW) {
    errno = EPROTONOSUPPORT;
    return -1;
  }
  const int fd = next_fd_++;
  sockets_[fd].nonblocking = (type & SOCK_NONBLOCK) != 0;
  last_fd_ = fd;
  return fd;
}

int FakeCanKernel::bind(int fd, const sockaddr* addr, socklen_t len) {
  std::lock_guard lock(mu_);
  auto it = sockets_.find(fd);
  if (it == sockets_.end()) {
    errno = EBADF;
    return -1;
  }
  if (len < static_cast<socklen_t>(sizeof(sockaddr_can))) {
    errno = EINVAL;
    return -1;
  }
  sockaddr_can a{};
  std::memcpy(&a, addr, sizeof a);
  if (a.can_family != AF_CAN) {
    errno = EINVAL;
    return -1;
  }
  if (a.can_ifindex != 0 && iface_by_index_locked(a.can_ifindex) == nullptr) {
    errno = ENODEV;
    return -1;
  }
  it->second.ifindex = a.can_ifindex;
  return 0;
}

int FakeCanKernel::setsockopt(int fd, int level, int name, const void* value, socklen_t len) {
  std::lock_guard lock(mu_);
  auto it = sockets_.find(fd);
  if (it == sockets_.end()) {
    errno = EBADF;
    return -1;
  }
  if (level == SOL_CAN_RAW && name == CAN_RAW_FILTER) {
    if (len % sizeof(can_filter) != 0) {
      errno = EINVAL;
      return -1;
    }
    std::vector<can_filter> f(len / sizeof(can_filter));
    if (len > 0) std::memcpy(f.data(), value, len);
    it->second.filters = std::move(f);
    return 0;
  }
  errno = ENOPROTOOPT;
  return -1;
}

int FakeCanKernel::ioctl(int fd, unsigned long request, void* arg) {
  std::lock_guard lock(mu_);
  auto it = sockets_.find(fd);
  if (it == sockets_.end()) {
    errno = EBADF;
    return -1;
  }
  if (request == SIOCGIFINDEX) {
    auto* ifr = static_cast<ifreq*>(arg);
    const std::string name(ifr->ifr_name, strnlen(ifr->ifr_name, IFNAMSIZ));
    auto i = ifaces_.find(name);
    if (i == ifaces_.end()) {
      errno = ENODEV;
      return -1;
    }
    ifr->ifr_ifindex = i->second.index;
    return 0;
  }
  if (request == SIOCGSTAMPNS) {
    if (it->second.last_stamp < 0) {
      errno = ENOENT;
      return -1;
    }
    auto* ts = static_cast<timespec*>(arg);
    ts->tv_sec = static_cast<time_t>(it->second.last_stamp / hal::kNsPerS);
    ts->tv_nsec = static_cast<long>(it->second.last_stamp % hal::kNsPerS);
    return 0;
  }
  errno = ENOTTY;
  return -1;
}

ssize_t FakeCanKernel::read(int fd, void* buf, size_t n) {
  std::unique_lock lock(mu_);
  auto it = sockets_.find(fd);
  if (it == sockets_.end()) {
    errno = EBADF;
    return -1;
  }
  Socket& s = it->second;
  if (!s.nonblocking) {
    cv_.wait(lock, [&] { return !s.rx.empty() || s.pending_error != 0; });
  }
  if (s.pending_error != 0) {
    errno = s.pending_error;
    s.pending_error = 0;
    return -1;
  }
  if (s.rx.empty()) {
    errno = EAGAIN;
    return -1;
  }
  if (n < sizeof(can_frame)) {
    errno = EINVAL;
    return -1;
  }
  std::memcpy(buf, &s.rx.front().frame, sizeof(can_frame));
  s.last_stamp = s.rx.front().realtime;
  s.rx.pop_front();
  return static_cast<ssize_t>(sizeof(can_frame));
}

ssize_t FakeCanKernel::write(int fd, const void* buf, size_t n) {
  std::lock_guard lock(mu_);
  auto it = sockets_.find(fd);
  if (it == sockets_.end()) {
    errno = EBADF;
    return -1;
  }
  if (n != sizeof(can_frame)) {
    errno = EINVAL;
    return -1;
  }
  Interface* iface = iface_by_index_locked(it->second.ifindex);
  if (iface == nullptr) {
    errno = it->second.ifindex == -1 ? ENODEV : ENXIO;
    return -1;
  }
  if (!iface->up) {
    errno = ENETDOWN;
    return -1;
  }
  if (tx_full_) {
    errno = ENOBUFS;
    return -1;
  }
  can_frame f{};
  std::memcpy(&f, buf, sizeof f);
  if (f.len > 8) {
    errno = EINVAL;
    return -1;
  }
  iface->tx.push_back(f);
  deliver_locked(iface->index, f, fd);
  return static_cast<ssize_t>(n);
}

int FakeCanKernel::poll(pollfd* fds, nfds_t n, int timeout_ms) {
  std::unique_lock lock(mu_);
  last_poll_timeout_ms_ = timeout_ms;
  auto ready = [&] {
    int count = 0;
    for (nfds_t i = 0; i < n; ++i) {
      fds[i].revents = 0;
      auto it = sockets_.find(fds[i].fd);
      if (it == sockets_.end()) {
        fds[i].revents = POLLNVAL;
      } else {
        if (it->second.pending_error != 0) fds[i].revents |= POLLERR;
        if (!it->second.rx.empty()) fds[i].revents |= static_cast<short>(fds[i].events & POLLIN);
        if (!tx_full_) fds[i].revents |= static_cast<short>(fds[i].events & POLLOUT);
      }
      if (fds[i].revents != 0) ++count;
    }
    return count;
  };
  int count = ready();
  if (count == 0 && timeout_ms != 0) {
    // Real waiting, so another thread can inject a frame; tests use short timeouts.
    const auto limit = std::chrono::milliseconds(timeout_ms < 0 ? 1000 : timeout_ms);
    cv_.wait_for(lock, limit, [&] { return (count = ready()) != 0; });
  }
  return count;
}

int FakeCanKernel::close(int fd) {
  std::lock_guard lock(mu_);
  if (sockets_.erase(fd) == 0) {
    errno = EBADF;
    return -1;
  }
  return 0;
}

hal::TimeNs FakeCanKernel::realtime_now() {
  std::lock_guard lock(mu_);
  return mono_ + offset_;
}
hal::TimeNs FakeCanKernel::monotonic_now() {
  std::lock_guard lock(mu_);
  return mono_;
}

}  // namespace test_support
