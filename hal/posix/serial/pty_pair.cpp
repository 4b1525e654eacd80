#include "hal/posix/serial/pty_pair.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>

namespace hal::posix {
namespace {

TimeNs now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void sleep_ns(TimeNs ns) noexcept {
  if (ns <= 0) return;
  timespec ts{static_cast<time_t>(ns / kNsPerS), static_cast<long>(ns % kNsPerS)};
  while (nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

int poll_ms(TimeNs ns) noexcept { return ns <= 0 ? 0 : static_cast<int>((ns + kNsPerMs - 1) / kNsPerMs); }

}  // namespace

PtyPair::~PtyPair() { hang_up(); }

int PtyPair::open(const std::string& link_path) {
  hang_up();
  const int m = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (m < 0) return errno;
  char name[128];
  if (grantpt(m) != 0 || unlockpt(m) != 0 || ptsname_r(m, name, sizeof name) != 0) {
    const int e = errno;
    ::close(m);
    return e;
  }
  // Termios calls on the master act on the slave: make the line raw before
  // any driver opens it, so no echo or line editing ever touches the bytes.
  termios tio{};
  if (tcgetattr(m, &tio) == 0) {
    cfmakeraw(&tio);
    tcsetattr(m, TCSANOW, &tio);
  }
  const int flags = fcntl(m, F_GETFL);
  fcntl(m, F_SETFL, flags | O_NONBLOCK);
  master_ = m;
  slave_path_ = name;
  link_path_ = link_path;
  if (!link_path_.empty()) {
    ::unlink(link_path_.c_str());
    if (::symlink(slave_path_.c_str(), link_path_.c_str()) != 0) {
      const int e = errno;
      hang_up();
      return e;
    }
  }
  return 0;
}

void PtyPair::hang_up() {
  if (!link_path_.empty()) ::unlink(link_path_.c_str());
  if (master_ >= 0) {
    ::close(master_);
    master_ = -1;
  }
}

bool PtyPair::peer_connected() const noexcept {
  if (master_ < 0) return false;
  pollfd p{master_, 0, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  return (p.revents & POLLHUP) == 0;
}

long PtyPair::read_some(std::uint8_t* buffer, std::size_t capacity, TimeNs timeout) noexcept {
  if (master_ < 0) return -1;
  const TimeNs deadline = now_ns() + timeout;
  for (;;) {
    const ssize_t n = ::read(master_, buffer, capacity);
    if (n > 0) return static_cast<long>(n);
    const int e = n < 0 ? errno : EAGAIN;
    if (e == EINTR) continue;
    const TimeNs left = deadline - now_ns();
    if (left <= 0) return 0;
    if (e == EIO) {  // no slave open: nothing can arrive; wait a little
      sleep_ns(left < 2 * kNsPerMs ? left : 2 * kNsPerMs);
      continue;
    }
    if (e != EAGAIN && e != EWOULDBLOCK) return 0;
    pollfd p{master_, POLLIN, 0};
    const int pr = ::poll(&p, 1, poll_ms(left));
    if (pr == 0) return 0;
    if (pr > 0 && (p.revents & POLLHUP) != 0 && (p.revents & POLLIN) == 0) {
      sleep_ns(left < 2 * kNsPerMs ? left : 2 * kNsPerMs);
    }
  }
}

bool PtyPair::write_all(const std::uint8_t* data, std::size_t n, TimeNs timeout) noexcept {
  if (master_ < 0) return false;
  const TimeNs deadline = now_ns() + timeout;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(master_, data + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    const int e = w < 0 ? errno : EAGAIN;
    if (e == EINTR) continue;
    if (e != EAGAIN && e != EWOULDBLOCK) return false;
    const TimeNs left = deadline - now_ns();
    if (left <= 0) return false;
    pollfd p{master_, POLLOUT, 0};
    ::poll(&p, 1, poll_ms(left < kNsPerMs ? left : kNsPerMs));
  }
  return true;
}

}  // namespace hal::posix
