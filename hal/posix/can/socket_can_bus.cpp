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
#include <cstdio>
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

kit::Error SocketCanBus::fail(const char* what, int err) noexcept {
  last_errno_ = err;
  kit::Errc code = kit::Errc::io;  // EPERM, EACCES and the rest
  switch (err) {
    case EAFNOSUPPORT:
    case EPROTONOSUPPORT:
    case ENETDOWN:
    case ENXIO:
    case ENODEV: code = kit::Errc::unavailable; break;
    case EAGAIN: code = kit::Errc::timeout; break;
    default: break;
  }
  return kit::system_call_error(code, name_, what, err);
}

kit::Error SocketCanBus::error(kit::Errc code, const char* reason) const noexcept {
  return kit::Error(code, name_, 0, reason);
}

kit::Status SocketCanBus::open(std::string_view interface_name) {
  close();
  // The name the errors give: the interface asked for (cut to what an ifreq holds).
  name_.assign(interface_name.substr(0, IFNAMSIZ));
  if (interface_name.empty() || interface_name.size() >= IFNAMSIZ) {
    last_errno_ = ENODEV;
    return error(kit::Errc::not_found, "not a CAN interface name (1 to 15 characters)");
  }
  const int fd = sys_.socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return fail("socket", errno);

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface_name.data(), interface_name.size());
  if (sys_.ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    sys_.close(fd);
    if (err == ENODEV) {
      last_errno_ = err;
      return error(kit::Errc::not_found, "no such interface");
    }
    return fail("SIOCGIFINDEX", err);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (sys_.bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    const int err = errno;
    sys_.close(fd);
    return fail("bind", err);
  }
  fd_ = fd;
  return {};
}

void SocketCanBus::close() noexcept {
  if (fd_ >= 0) sys_.close(fd_);
  fd_ = -1;
}

kit::Status SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "set_filters on a closed bus");
  if (filters.size() > kMaxFilters) return error(kit::Errc::invalid_argument, "more than 16 filters");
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
  if (sys_.setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw.data(), len) < 0) return fail("CAN_RAW_FILTER", errno);
  return {};
}

kit::Result<bool> SocketCanBus::wait(short events, TimeNs timeout) noexcept {
  pollfd p{fd_, events, 0};
  const int n = sys_.poll(&p, 1, timeout_ms(timeout));
  if (n < 0) {
    if (errno == EINTR) return false;
    return fail("poll", errno);
  }
  if (n == 0) return false;
  if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & events) == 0) {
    last_errno_ = ENETDOWN;
    return error(kit::Errc::unavailable, "poll: the interface went down");
  }
  return true;
}

kit::Status SocketCanBus::send(const CanFrame& frame, TimeNs timeout) {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "send on a closed bus");
  if (frame.len > 8 || (frame.id & ~(frame.extended ? kCanExtendedIdMask : kCanStandardIdMask)) != 0) {
    return error(kit::Errc::invalid_argument, "send: a frame longer than 8 bytes or an id out of range");
  }
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.remote ? CAN_RTR_FLAG : 0u);
  raw.len = frame.len;
  std::memcpy(raw.data, frame.data.data(), frame.len);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t n = sys_.write(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) return {};
    if (n >= 0) {
      last_errno_ = EIO;
      return error(kit::Errc::io, "write: a short write");
    }
    // ENOBUFS: the interface's transmit queue is full (the kernel says so
    // instead of EAGAIN for CAN); wait for room once.
    if ((errno != EAGAIN && errno != ENOBUFS) || attempt == 1) return fail("write", errno == ENOBUFS ? EAGAIN : errno);
    const kit::Result<bool> room = wait(POLLOUT, timeout);
    if (!room) return room.error();
    if (!*room) break;
  }
  return error(kit::Errc::timeout, "write: the transmit queue stayed full");
}

kit::Result<bool> SocketCanBus::receive(CanFrame& out, TimeNs timeout) {
  if (fd_ < 0) return error(kit::Errc::failed_precondition, "receive on a closed bus");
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
      return true;
    }
    if (n >= 0) {
      last_errno_ = EIO;
      return error(kit::Errc::io, "read: a short read");
    }
    if (errno != EAGAIN) return fail("read", errno);
    if (waited) return false;
    const kit::Result<bool> ready = wait(POLLIN, timeout);
    if (!ready) return ready.error();
    if (!*ready) return false;
    waited = true;
  }
}

}  // namespace hal::posix
