#include "hal/posix/serial/posix_serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>

namespace hal::posix {
namespace {

TimeNs monotonic_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

// poll() takes milliseconds: round up so a 0.5 ms timeout still waits.
int to_poll_ms(TimeNs ns) noexcept {
  if (ns <= 0) return 0;
  const TimeNs ms = (ns + kNsPerMs - 1) / kNsPerMs;
  return ms > 1'000'000 ? 1'000'000 : static_cast<int>(ms);
}

bool is_disconnect_errno(int e) noexcept { return e == EIO || e == ENXIO || e == ENODEV || e == EPIPE; }

SerialResult failure(SerialError error, int e, std::size_t bytes = 0) noexcept {
  SerialResult r;
  r.bytes = bytes;
  r.error = error;
  r.sys_errno = e;
  return r;
}

speed_t standard_speed(std::uint32_t baud) noexcept {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    default: return B0;
  }
}

}  // namespace

PosixSerialPort::~PosixSerialPort() { close(); }

SerialResult PosixSerialPort::open(const char* path, std::uint32_t baud) noexcept {
  close();
  if (baud == 0) return failure(SerialError::bad_baud, EINVAL);
  const int fd = ::open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    return failure(e == EBUSY ? SerialError::busy : SerialError::open_failed, e);
  }
  auto fail_closing = [fd](SerialError error) noexcept {
    const int e = errno;
    ::close(fd);
    return failure(error, e);
  };
  if (ioctl(fd, TIOCEXCL) != 0) return fail_closing(SerialError::config_failed);
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) return fail_closing(SerialError::config_failed);
  cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;  // reads never block: poll() does the waiting
  tio.c_cc[VTIME] = 0;
  const speed_t standard = standard_speed(baud);
  if (standard != B0 && cfsetspeed(&tio, standard) != 0) return fail_closing(SerialError::bad_baud);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) return fail_closing(SerialError::config_failed);
  if (standard == B0) {
    const int e = set_tty_baud(fd, baud);
    if (e != 0) {
      ::close(fd);
      return failure(SerialError::bad_baud, e);
    }
  }
  tcflush(fd, TCIOFLUSH);  // nothing stale from before we owned the port
  fd_ = fd;
  return {};
}

SerialResult PosixSerialPort::read(std::uint8_t* buffer, std::size_t capacity, TimeNs timeout) noexcept {
  if (fd_ < 0) return failure(SerialError::not_open, EBADF);
  if (capacity == 0) return {};
  const TimeNs deadline = monotonic_now() + timeout;
  for (;;) {
    const ssize_t n = ::read(fd_, buffer, capacity);
    if (n > 0) {
      SerialResult r;
      r.bytes = static_cast<std::size_t>(n);
      return r;
    }
    // With VMIN = VTIME = 0 an empty tty reads 0 (not EAGAIN); so does a
    // hung-up one, which poll() then tells apart by POLLHUP.
    if (n < 0) {
      const int e = errno;
      if (e == EINTR) continue;
      if (is_disconnect_errno(e)) return failure(SerialError::disconnected, e);
      if (e != EAGAIN && e != EWOULDBLOCK) return failure(SerialError::io, e);
    }
    const TimeNs left = deadline - monotonic_now();
    if (left <= 0) return failure(SerialError::timeout, 0);
    pollfd p{fd_, POLLIN, 0};
    const int pr = ::poll(&p, 1, to_poll_ms(left));
    if (pr < 0) {
      if (errno == EINTR) continue;
      return failure(SerialError::io, errno);
    }
    if (pr == 0) return failure(SerialError::timeout, 0);
    if ((p.revents & POLLNVAL) != 0) return failure(SerialError::io, EBADF);
    if ((p.revents & (POLLHUP | POLLERR)) != 0) {
      // Hung up: hand out what is still buffered, then report the loss.
      const ssize_t rest = ::read(fd_, buffer, capacity);
      if (rest > 0) {
        SerialResult r;
        r.bytes = static_cast<std::size_t>(rest);
        return r;
      }
      return failure(SerialError::disconnected, rest < 0 ? errno : EIO);
    }
  }
}

SerialResult PosixSerialPort::write_all(const std::uint8_t* data, std::size_t n, TimeNs timeout) noexcept {
  if (fd_ < 0) return failure(SerialError::not_open, EBADF);
  const TimeNs deadline = monotonic_now() + timeout;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd_, data + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    const int e = w < 0 ? errno : EAGAIN;
    if (e == EINTR) continue;
    if (is_disconnect_errno(e)) return failure(SerialError::disconnected, e, done);
    if (e != EAGAIN && e != EWOULDBLOCK) return failure(SerialError::io, e, done);
    const TimeNs left = deadline - monotonic_now();
    if (left <= 0) return failure(SerialError::timeout, 0, done);
    pollfd p{fd_, POLLOUT, 0};
    const int pr = ::poll(&p, 1, to_poll_ms(left));
    if (pr < 0 && errno != EINTR) return failure(SerialError::io, errno, done);
    if (pr == 0) return failure(SerialError::timeout, 0, done);
    if (pr > 0 && (p.revents & POLLHUP) != 0) return failure(SerialError::disconnected, EIO, done);
  }
  SerialResult r;
  r.bytes = done;
  return r;
}

void PosixSerialPort::discard_input() noexcept {
  if (fd_ >= 0) tcflush(fd_, TCIFLUSH);
}

void PosixSerialPort::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);  // not retried on EINTR: Linux releases the descriptor anyway
    fd_ = -1;
  }
}

}  // namespace hal::posix
