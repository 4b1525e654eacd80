#include "hal/posix/udp/udp_port.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

namespace hal::posix {
namespace {

sockaddr_in to_sockaddr(const DatagramAddress& a) noexcept {
  sockaddr_in s{};
  s.sin_family = AF_INET;
  s.sin_addr.s_addr = htonl(a.ipv4);
  s.sin_port = htons(a.port);
  return s;
}

bool is_unreachable_errno(int e) noexcept {
  return e == ECONNREFUSED || e == ENETUNREACH || e == EHOSTUNREACH || e == ENETDOWN || e == EHOSTDOWN;
}

}  // namespace

bool parse_udp_address(const char* text, DatagramAddress& out, std::uint16_t default_port) noexcept {
  if (text == nullptr) return false;
  std::uint32_t ip = 0;
  const char* p = text;
  for (int octet = 0; octet < 4; ++octet) {
    if (octet > 0) {
      if (*p != '.') return false;
      ++p;
    }
    if (*p < '0' || *p > '9') return false;
    std::uint32_t v = 0;
    int digits = 0;
    while (*p >= '0' && *p <= '9') {
      v = v * 10 + static_cast<std::uint32_t>(*p - '0');
      if (++digits > 3 || v > 255) return false;
      ++p;
    }
    ip = (ip << 8) | v;
  }
  std::uint32_t port = default_port;
  if (*p == ':') {
    ++p;
    if (*p < '0' || *p > '9') return false;
    port = 0;
    while (*p >= '0' && *p <= '9') {
      port = port * 10 + static_cast<std::uint32_t>(*p - '0');
      if (port > 65535) return false;
      ++p;
    }
  }
  if (*p != '\0' || port == 0) return false;
  out.ipv4 = ip;
  out.port = static_cast<std::uint16_t>(port);
  return true;
}

DatagramResult UdpPort::fail(DatagramError e, int err) noexcept {
  ++errors_[static_cast<std::size_t>(e)];
  DatagramResult r;
  r.error = e;
  r.sys_errno = err;
  return r;
}

DatagramResult UdpPort::open(const UdpConfig& config) noexcept {
  close();
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(DatagramError::socket_failed, errno);
  const sockaddr_in local = to_sockaddr(config.local);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const int e = errno;
    ::close(fd);
    return fail(DatagramError::bind_failed, e);
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    const int e = errno;
    ::close(fd);
    return fail(DatagramError::socket_failed, e);
  }
  fd_ = fd;
  local_port_ = ntohs(bound.sin_port);
  peer_ = config.peer;
  learnt_ = false;
  return {};
}

void UdpPort::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  local_port_ = 0;
}

DatagramResult UdpPort::send(const std::uint8_t* data, std::size_t n) noexcept {
  if (fd_ < 0) return fail(DatagramError::not_open, 0);
  if (peer_.port == 0) return fail(DatagramError::no_peer, 0);
  const sockaddr_in to = to_sockaddr(peer_);
  const ssize_t r = ::sendto(fd_, data, n, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (r < 0) {
    const int e = errno;
    if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) return fail(DatagramError::would_block, e);
    if (e == EMSGSIZE) return fail(DatagramError::too_big, e);
    if (is_unreachable_errno(e)) return fail(DatagramError::unreachable, e);
    return fail(DatagramError::io, e);
  }
  ++sent_;
  DatagramResult ok;
  ok.bytes = static_cast<std::size_t>(r);
  return ok;
}

DatagramResult UdpPort::receive(std::uint8_t* buffer, std::size_t capacity) noexcept {
  if (fd_ < 0) return fail(DatagramError::not_open, 0);
  sockaddr_in from{};
  socklen_t len = sizeof from;
  // MSG_TRUNC: the datagram's real length comes back, so a cut one is seen.
  const ssize_t r = ::recvfrom(fd_, buffer, capacity, MSG_DONTWAIT | MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &len);
  if (r < 0) {
    const int e = errno;
    if (e == EAGAIN || e == EWOULDBLOCK) {
      DatagramResult none;
      none.error = DatagramError::would_block;
      none.sys_errno = e;
      return none;  // nothing there: the normal case of a poll, not a failure
    }
    if (is_unreachable_errno(e)) return fail(DatagramError::unreachable, e);
    return fail(DatagramError::io, e);
  }
  DatagramAddress src{ntohl(from.sin_addr.s_addr), ntohs(from.sin_port)};
  if (static_cast<std::size_t>(r) > capacity) {
    DatagramResult t = fail(DatagramError::truncated, 0);
    t.from = src;
    return t;
  }
  ++received_;
  if (peer_.port == 0) {
    peer_ = src;
    learnt_ = true;
  } else if (!(src == peer_)) {
    ++foreign_;
  }
  DatagramResult ok;
  ok.bytes = static_cast<std::size_t>(r);
  ok.from = src;
  return ok;
}

}  // namespace hal::posix
