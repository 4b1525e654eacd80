#include "hal/posix/can/socket_can_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <linux/sockios.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

namespace hal::posix {

namespace {

class SystemCanSyscalls final : public CanSyscalls {
 public:
  int socket(int domain, int type, int protocol) override { return ::socket(domain, type, protocol); }
  int bind(int fd, const sockaddr* addr, socklen_t len) override { return ::bind(fd, addr, len); }
  int setsockopt(int fd, int level, int name, const void* value, socklen_t len) override {
    return ::setsockopt(fd, level, name, value, len);
  }
  int ioctl(int fd, unsigned long request, void* arg) override { return ::ioctl(fd, request, arg); }
  ssize_t read(int fd, void* buf, size_t n) override { return ::read(fd, buf, n); }
  ssize_t write(int fd, const void* buf, size_t n) override { return ::write(fd, buf, n); }
  int poll(pollfd* fds, nfds_t n, int timeout_ms) override { return ::poll(fds, n, timeout_ms); }
  int close(int fd) override { return ::close(fd); }
  TimeNs realtime_now() override { return now(CLOCK_REALTIME); }
  TimeNs monotonic_now() override { return now(CLOCK_MONOTONIC); }

 private:
  static TimeNs now(clockid_t id) {
    timespec ts{};
    ::clock_gettime(id, &ts);
    return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
  }
};

int timeout_ms(TimeNs timeout) noexcept {
  if (timeout <= 0) return 0;
  const TimeNs ms = (timeout + kNsPerMs - 1) / kNsPerMs;  // round up: never wait less than asked
  return ms > 1'000'000'000 ? 1'000'000'000 : static_cast<int>(ms);
}

}  // namespace

CanSyscalls& system_can_syscalls() noexcept {
  static SystemCanSyscalls sys;
  return sys;
}

CanError SocketCanBus::fail(int err) noexcept {
  last_errno_ = err;
  switch (err) {
    case EAFNOSUPPORT:
    case EPROTONOSUPPORT: return CanError::not_supported;
    case EPERM:
    case EACCES: return CanError::permission;
    case EAGAIN: return CanError::timeout;
    case ENETDOWN:
    case ENXIO:
    case ENODEV: return CanError::interface_down;
    default: return CanError::io;
  }
}

CanError SocketCanBus::open(std::string_view interface_name) {
  close();
  if (interface_name.empty() || interface_name.size() >= IFNAMSIZ) {
    last_errno_ = ENODEV;
    return CanError::no_such_interface;
  }
  const int fd = sys_.socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return fail(errno);

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface_name.data(), interface_name.size());
  if (sys_.ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    sys_.close(fd);
    last_errno_ = err;
    return err == ENODEV ? CanError::no_such_interface : fail(err);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (sys_.bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    const int err = errno;
    sys_.close(fd);
    return fail(err);
  }
  fd_ = fd;
  name_.assign(interface_name);
  return CanError::ok;
}

void SocketCanBus::close() noexcept {
  if (fd_ >= 0) sys_.close(fd_);
  fd_ = -1;
}

CanError SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  if (fd_ < 0) return CanError::not_open;
  if (filters.size() > kMaxFilters) return CanError::too_many_filters;
  std::array<can_filter, kMaxFilters> raw{};
  for (std::size_t i = 0; i < filters.size(); ++i) {
    const CanFilter& f = filters[i];
    const std::uint32_t id_mask = f.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
    // CAN_EFF_FLAG in the mask makes the kind of frame part of the match;
    // CAN_RTR_FLAG in the mask drops remote frames.
    raw[i].can_id = (f.id & id_mask) | (f.extended ? CAN_EFF_FLAG : 0u);
    raw[i].can_mask = (f.mask & id_mask) | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  // An empty filter list would make the kernel drop everything; the interface
  // says "empty: accept all", which is one filter with a zero mask.
  socklen_t len = static_cast<socklen_t>(filters.size() * sizeof(can_filter));
  if (filters.empty()) {
    raw[0].can_id = 0;
    raw[0].can_mask = 0;
    len = sizeof(can_filter);
  }
  if (sys_.setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw.data(), len) < 0) return fail(errno);
  return CanError::ok;
}

CanError SocketCanBus::wait(short events, TimeNs timeout) noexcept {
  pollfd p{fd_, events, 0};
  const int n = sys_.poll(&p, 1, timeout_ms(timeout));
  if (n < 0) return errno == EINTR ? CanError::timeout : fail(errno);
  if (n == 0) return CanError::timeout;
  if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & events) == 0) {
    last_errno_ = ENETDOWN;
    return CanError::interface_down;
  }
  return CanError::ok;
}

CanError SocketCanBus::send(const CanFrame& frame, TimeNs timeout) {
  if (fd_ < 0) return CanError::not_open;
  if (frame.len > 8 || (frame.id & ~(frame.extended ? kCanExtendedIdMask : kCanStandardIdMask)) != 0) {
    return CanError::invalid_frame;
  }
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.remote ? CAN_RTR_FLAG : 0u);
  raw.len = frame.len;
  std::memcpy(raw.data, frame.data.data(), frame.len);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t n = sys_.write(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) return CanError::ok;
    if (n >= 0) {
      last_errno_ = EIO;
      return CanError::io;
    }
    // ENOBUFS: the interface's transmit queue is full (the kernel says so
    // instead of EAGAIN for CAN); wait for room once.
    if ((errno != EAGAIN && errno != ENOBUFS) || attempt == 1) return fail(errno == ENOBUFS ? EAGAIN : errno);
    if (const CanError e = wait(POLLOUT, timeout); e != CanError::ok) return e;
  }
  return CanError::timeout;
}

CanError SocketCanBus::receive(CanFrame& out, TimeNs timeout) {
  if (fd_ < 0) return CanError::not_open;
  bool waited = false;
  for (;;) {
    can_frame raw{};
    const ssize_t n = sys_.read(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      if ((raw.can_id & CAN_ERR_FLAG) != 0) continue;  // not asked for; never handed out
      out.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
      out.remote = (raw.can_id & CAN_RTR_FLAG) != 0;
      out.id = raw.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      out.len = raw.len > 8 ? 8 : raw.len;
      out.data = {};
      std::memcpy(out.data.data(), raw.data, out.len);
      // The kernel's receive stamp is on the realtime clock; shift it by the
      // current realtime-monotonic offset. Without one, the read time.
      timespec ts{};
      const TimeNs mono = sys_.monotonic_now();
      if (sys_.ioctl(fd_, SIOCGSTAMPNS, &ts) == 0) {
        const TimeNs stamp = static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
        const TimeNs age = sys_.realtime_now() - stamp;
        out.timestamp = (age >= 0 && age < 10 * kNsPerS) ? mono - age : mono;
      } else {
        out.timestamp = mono;
      }
      return CanError::ok;
    }
    if (n >= 0) {
      last_errno_ = EIO;
      return CanError::io;
    }
    if (errno != EAGAIN) return fail(errno);
    if (waited) return CanError::timeout;
    if (const CanError e = wait(POLLIN, timeout); e != CanError::ok) return e;
    waited = true;
  }
}

}  // namespace hal::posix
