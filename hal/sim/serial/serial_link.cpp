#include "hal/sim/serial/serial_link.hpp"

#include <cerrno>
#include <cstring>

namespace hal::sim {
namespace {
SerialResult failure(SerialError e, int sys_errno, std::size_t bytes = 0) noexcept {
  SerialResult r;
  r.bytes = bytes;
  r.error = e;
  r.sys_errno = sys_errno;
  return r;
}
}  // namespace

SerialLink::SerialLink(const Clock& clock, std::string path, std::uint32_t baud, std::size_t capacity)
    : clock_(clock), path_(std::move(path)) {
  byte_time_ = baud > 0 ? 10 * kNsPerS / static_cast<TimeNs>(baud) : 0;
  for (Queue* q : {&to_host_, &to_device_}) {
    q->bytes.resize(capacity);
    q->due.resize(capacity);
  }
}

std::size_t SerialLink::Queue::push(const std::uint8_t* data, std::size_t n, TimeNs now, TimeNs byte_time) noexcept {
  const std::size_t cap = bytes.size();
  std::size_t done = 0;
  if (last_due < now) last_due = now;
  for (; done < n && size < cap; ++done) {
    const std::size_t at = (head + size) % cap;
    last_due += byte_time;  // the line is busy until the previous byte is out
    bytes[at] = data[done];
    due[at] = last_due;
    ++size;
  }
  lost += n - done;
  return done;
}

std::size_t SerialLink::Queue::pop_due(std::uint8_t* out, std::size_t capacity, TimeNs now) noexcept {
  const std::size_t cap = bytes.size();
  std::size_t n = 0;
  while (n < capacity && size > 0 && due[head] <= now) {
    out[n++] = bytes[head];
    head = (head + 1) % cap;
    --size;
  }
  moved += n;
  return n;
}

SerialResult SerialLink::Host::open(const char* path, std::uint32_t baud) noexcept {
  close();
  if (baud == 0) return failure(SerialError::bad_baud, EINVAL);
  if (path == nullptr || link_.path_ != path || !link_.plugged_) return failure(SerialError::open_failed, ENOENT);
  link_.host_open_ = true;
  link_.host_lost_ = false;
  link_.to_host_.clear();  // nothing stale from before we owned the port
  return {};
}

SerialResult SerialLink::Host::read(std::uint8_t* buffer, std::size_t capacity, TimeNs /*timeout: never waits*/) noexcept {
  if (!link_.host_open_) return failure(SerialError::not_open, EBADF);
  if (link_.host_lost_) return failure(SerialError::disconnected, EIO);
  if (capacity == 0) return {};
  const std::size_t n = link_.to_host_.pop_due(buffer, capacity, link_.clock_.now());
  if (n == 0) return failure(SerialError::timeout, 0);
  SerialResult r;
  r.bytes = n;
  return r;
}

SerialResult SerialLink::Host::write_all(const std::uint8_t* data, std::size_t n, TimeNs /*timeout*/) noexcept {
  if (!link_.host_open_) return failure(SerialError::not_open, EBADF);
  if (link_.host_lost_) return failure(SerialError::disconnected, EIO);
  const std::size_t done = link_.to_device_.push(data, n, link_.clock_.now(), link_.byte_time_);
  if (done < n) return failure(SerialError::timeout, 0, done);
  SerialResult r;
  r.bytes = n;
  return r;
}

void SerialLink::Host::close() noexcept {
  if (!link_.host_open_) return;
  link_.host_open_ = false;
  link_.host_lost_ = false;
  link_.to_host_.clear();
}

int SerialLink::Device::plug() noexcept {
  link_.plugged_ = true;
  return 0;
}

void SerialLink::Device::unplug() noexcept {
  if (!link_.plugged_) return;
  link_.plugged_ = false;
  if (link_.host_open_) link_.host_lost_ = true;
  link_.to_host_.clear();
  link_.to_device_.clear();
}

long SerialLink::Device::read(std::uint8_t* buffer, std::size_t capacity, TimeNs /*wait: never waits*/) noexcept {
  if (!link_.plugged_) return -1;
  return static_cast<long>(link_.to_device_.pop_due(buffer, capacity, link_.clock_.now()));
}

bool SerialLink::Device::write(const std::uint8_t* data, std::size_t n) noexcept {
  if (!link_.plugged_) return false;
  if (!link_.host_open_ || link_.host_lost_) {
    link_.to_host_.lost += n;  // nobody listens
    return true;
  }
  return link_.to_host_.push(data, n, link_.clock_.now(), link_.byte_time_) == n;
}

}  // namespace hal::sim
