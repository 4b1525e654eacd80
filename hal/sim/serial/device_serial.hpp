#pragma once
// The device's side of a serial line, as a byte-level emulator (URG, AscTec)
// sees it. Two implementations: a pseudo-terminal master for the vehicle's
// path (hal/sim/emulators/pty_device_serial.hpp: the driver opens the slave
// through the kernel, on real time) and the in-process SerialLink
// (serial_link.hpp: the driver's hal::SerialPort in the same thread, on a
// virtual clock, for lockstep simulation).
#include <cstddef>
#include <cstdint>

#include "hal/time.hpp"

namespace hal::sim {

class DeviceSerial {
 public:
  virtual ~DeviceSerial() = default;
  // The device appears (plugged in, powered up). Returns 0 or an errno.
  virtual int plug() noexcept = 0;
  // The device vanishes: the host's open port reports kDisconnected and
  // opening it fails until plug().
  virtual void unplug() noexcept = 0;
  virtual bool plugged() const noexcept = 0;
  // What the host sent, waiting at most `wait` for it (a lockstep link never
  // waits). Returns the bytes read (0: nothing, or no host has the port
  // open), or -1 when unplugged.
  virtual long read(std::uint8_t* buffer, std::size_t capacity, TimeNs wait) noexcept = 0;
  // Sends n bytes towards the host. False if they could not all go.
  virtual bool write(const std::uint8_t* data, std::size_t n) noexcept = 0;
};

}  // namespace hal::sim
