#pragma once
// A byte-stream serial port: what the URG and AscTec drivers talk through. One
// interface serves the vehicle's tty (hal/posix/serial), a pseudo-terminal in
// tests and the simulator's emulators.
//
// No exceptions in the I/O path: every call returns a SerialResult that says
// how many bytes moved and, when something went wrong, why (with errno).
// kDisconnected means the device vanished (USB unplugged, pty hung up): the
// caller closes the port and opens it again later.
#include <cstddef>
#include <cstdint>

#include "hal/time.hpp"

namespace hal {

enum class SerialError : std::uint8_t {
  none = 0,
  not_open,        // call on a closed port
  open_failed,     // open() of the path failed (errno says why: ENOENT, EACCES, ...)
  busy,           // another process holds the port exclusively (EBUSY)
  bad_baud,        // the baud rate cannot be set on this device
  config_failed,   // termios set-up failed
  timeout,        // nothing arrived (read) or could be sent (write) in time
  disconnected,   // the device went away (EIO, ENXIO, hang-up)
  io,             // any other system error
};

constexpr const char* to_string(SerialError e) noexcept {
  switch (e) {
    case SerialError::none: return "none";
    case SerialError::not_open: return "not open";
    case SerialError::open_failed: return "open failed";
    case SerialError::busy: return "busy";
    case SerialError::bad_baud: return "bad baud rate";
    case SerialError::config_failed: return "config failed";
    case SerialError::timeout: return "timeout";
    case SerialError::disconnected: return "disconnected";
    case SerialError::io: return "i/o error";
  }
  return "?";
}

struct SerialResult {
  std::size_t bytes = 0;      // bytes read or written (also on a partial write that then failed)
  SerialError error = SerialError::none;
  int sys_errno = 0;          // errno of the failing call, 0 when none
  bool ok() const noexcept { return error == SerialError::none; }
};

class SerialPort {
 public:
  virtual ~SerialPort() = default;
  // Opens path as a raw 8N1 port at baud (any rate, also non-standard ones)
  // with exclusive access. Opening an open port closes it first.
  virtual SerialResult open(const char* path, std::uint32_t baud) noexcept = 0;
  // Reads at most capacity bytes, waiting at most timeout for the first one.
  // Returns what arrived (bytes > 0), or kTimeout, or an error. A timeout of
  // 0 polls: what is there, never a wait (a driver's lockstep step). The
  // in-process hal::sim::SerialLink never waits whatever the timeout: its
  // bytes arrive as the virtual clock moves.
  virtual SerialResult read(std::uint8_t* buffer, std::size_t capacity, TimeNs timeout) noexcept = 0;
  // Writes all n bytes, waiting at most timeout in total for the device to take them.
  virtual SerialResult write_all(const std::uint8_t* data, std::size_t n, TimeNs timeout) noexcept = 0;
  // Drops bytes received but not yet read.
  virtual void discard_input() noexcept = 0;
  virtual void close() noexcept = 0;
  virtual bool is_open() const noexcept = 0;
};

}  // namespace hal
