#include "hal/sim/serial/pty_bridge.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace hal::sim {
namespace {

// A new pty's master reports no hang-up until a slave has been opened and
// closed once; so open and close it here, and peer_connected() is false
// until the driver opens it.
int open_pty(posix::PtyPair& pty, const std::string& link) {
  if (const int e = pty.open(link); e != 0) return e;
  const int s = ::open(pty.slave_path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (s < 0) {
    const int e = errno;
    pty.hang_up();
    return e;
  }
  ::close(s);
  return 0;
}

}  // namespace

std::uint8_t* PtyBridge::Held::tail_span(std::size_t& n) noexcept {
  const std::size_t cap = bytes.size();
  const std::size_t tail = (head + size) % cap;
  n = size == cap ? 0 : (tail >= head ? cap - tail : head - tail);
  return bytes.data() + tail;
}

const std::uint8_t* PtyBridge::Held::head_span(std::size_t& n) const noexcept {
  const std::size_t cap = bytes.size();
  n = std::min(size, cap - head);
  return bytes.data() + head;
}

PtyBridge::PtyBridge(SerialPort& host, std::string host_path, std::uint32_t baud, std::string link_path,
                     std::size_t capacity)
    : host_(host), host_path_(std::move(host_path)), baud_(baud), link_path_(std::move(link_path)) {
  to_device_.bytes.resize(capacity);
  to_pty_.bytes.resize(capacity);
}

PtyBridge::~PtyBridge() { close(); }

int PtyBridge::open() {
  close();
  const SerialResult r = host_.open(host_path_.c_str(), baud_);
  if (!r.ok()) return r.sys_errno != 0 ? r.sys_errno : EIO;
  if (const int e = open_pty(pty_, link_path_); e != 0) {
    host_.close();
    return e;
  }
  host_down_ = false;
  return 0;
}

void PtyBridge::close() noexcept {
  pty_.hang_up();
  if (host_.is_open()) host_.close();
  to_device_.clear();
  to_pty_.clear();
  host_down_ = false;
  peer_ = false;
}

void PtyBridge::hang_up() noexcept {
  counters_.dropped_hang_up += to_device_.size + to_pty_.size;
  to_device_.clear();
  to_pty_.clear();
  pty_.hang_up();
  host_.close();
  host_down_ = true;
  peer_ = false;
  ++counters_.hang_ups;
}

void PtyBridge::try_replug() noexcept {
  if (!host_.open(host_path_.c_str(), baud_).ok()) return;  // still unplugged
  if (open_pty(pty_, link_path_) != 0) {
    host_.close();
    ++counters_.errors;
    return;
  }
  host_down_ = false;
  ++counters_.replugs;
}

void PtyBridge::step() noexcept {
  if (host_down_) try_replug();
  if (host_down_ || !pty_.is_open()) return;
  const bool peer = pty_.peer_connected();
  if (peer && !peer_) ++counters_.peer_opens;
  if (!peer && peer_) {
    // The reader closed the slave: what it had not read goes with it.
    counters_.dropped_no_reader += to_pty_.size;
    to_pty_.clear();
  }
  peer_ = peer;
  relay_to_device();
  if (!host_down_) relay_to_pty();
  counters_.held_max = std::max<std::uint64_t>(counters_.held_max, std::max(to_device_.size, to_pty_.size));
}

void PtyBridge::relay_to_device() noexcept {
  const int fd = pty_.master_fd();
  for (;;) {
    // What is held goes first, as far as the host end takes it.
    while (to_device_.size > 0) {
      std::size_t n = 0;
      const std::uint8_t* p = to_device_.head_span(n);
      const SerialResult r = host_.write_all(p, n, 0);
      to_device_.consumed(r.bytes);
      counters_.to_device += r.bytes;
      if (r.error == SerialError::disconnected) {
        hang_up();
        return;
      }
      if (!r.ok()) {
        if (r.error != SerialError::timeout) ++counters_.errors;
        break;
      }
    }
    std::size_t room = 0;
    std::uint8_t* q = to_device_.tail_span(room);
    if (room == 0) return;  // the device takes no more for now: the rest waits in the pty
    const ssize_t k = ::read(fd, q, room);
    if (k <= 0) {
      // EAGAIN: nothing written; EIO: no process has the slave open.
      if (k < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EIO && errno != EINTR) ++counters_.errors;
      return;
    }
    to_device_.appended(static_cast<std::size_t>(k));
  }
}

void PtyBridge::relay_to_pty() noexcept {
  const int fd = pty_.master_fd();
  for (;;) {
    while (to_pty_.size > 0 && peer_) {
      std::size_t n = 0;
      const std::uint8_t* p = to_pty_.head_span(n);
      const ssize_t w = ::write(fd, p, n);
      if (w <= 0) {
        if (w < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
          if (errno != EIO) ++counters_.errors;  // EIO: the reader closed meanwhile
        }
        break;
      }
      to_pty_.consumed(static_cast<std::size_t>(w));
      counters_.to_pty += static_cast<std::uint64_t>(w);
    }
    if (!peer_ && to_pty_.size > 0) {
      counters_.dropped_no_reader += to_pty_.size;  // nobody listens: lost, as on the line
      to_pty_.clear();
    }
    std::size_t room = 0;
    std::uint8_t* q = to_pty_.tail_span(room);
    if (room == 0) return;  // the reader is slow: the rest waits in the link
    const SerialResult r = host_.read(q, room, 0);
    to_pty_.appended(r.bytes);
    if (r.error == SerialError::disconnected) {
      hang_up();
      return;
    }
    if (r.bytes == 0) {
      if (!r.ok() && r.error != SerialError::timeout) ++counters_.errors;
      return;
    }
  }
}

}  // namespace hal::sim
