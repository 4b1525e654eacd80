#pragma once
// DeviceSerial on the master side of a pseudo-terminal: the vehicle's path.
// The driver under test opens path() (a stable link to the slave, like
// udev's /dev/serial/by-id names) through the kernel, on real time.
#include <string>

#include "hal/posix/serial/pty_pair.hpp"
#include "hal/sim/serial/device_serial.hpp"

namespace hal::sim {

class PtyDeviceSerial final : public DeviceSerial {
 public:
  explicit PtyDeviceSerial(std::string link_path = {}) : link_(std::move(link_path)) {}

  // Creates the pty (and the link). With no link path the first slave path
  // becomes the device's path.
  int plug() noexcept override {
    const int e = pty_.open(link_);
    if (e == 0 && link_.empty()) link_ = pty_.slave_path();
    return e;
  }
  void unplug() noexcept override { pty_.hang_up(); }
  bool plugged() const noexcept override { return pty_.is_open(); }
  long read(std::uint8_t* buffer, std::size_t capacity, TimeNs wait) noexcept override {
    return pty_.read_some(buffer, capacity, wait);
  }
  bool write(const std::uint8_t* data, std::size_t n) noexcept override {
    return pty_.write_all(data, n, 50 * kNsPerMs);
  }
  const std::string& path() const noexcept { return link_; }

 private:
  std::string link_;
  posix::PtyPair pty_;
};

}  // namespace hal::sim
