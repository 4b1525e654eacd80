#pragma once
// hal::SerialPort over a POSIX tty: termios raw 8N1, any baud rate (standard
// rates through cfsetspeed, others through termios2/BOTHER), exclusive open
// (TIOCEXCL), poll()-based timeouts, EINTR restarted, and a vanished device
// (EIO, ENXIO, POLLHUP) reported as SerialError::disconnected.
#include "hal/serial_port.hpp"

namespace hal::posix {

class PosixSerialPort final : public SerialPort {
 public:
  PosixSerialPort() = default;
  ~PosixSerialPort() override;
  PosixSerialPort(const PosixSerialPort&) = delete;
  PosixSerialPort& operator=(const PosixSerialPort&) = delete;

  SerialResult open(const char* path, std::uint32_t baud) noexcept override;
  SerialResult read(std::uint8_t* buffer, std::size_t capacity, TimeNs timeout) noexcept override;
  SerialResult write_all(const std::uint8_t* data, std::size_t n, TimeNs timeout) noexcept override;
  void discard_input() noexcept override;
  void close() noexcept override;
  bool is_open() const noexcept override { return fd_ >= 0; }

  // The descriptor, for tests (TIOCGEXCL, tcgetattr); -1 when closed.
  int fd() const noexcept { return fd_; }

 private:
  int fd_ = -1;
};

// Sets the tty's input and output speed to baud, also a non-standard rate.
// Returns 0 or an errno. Exposed for tests.
int set_tty_baud(int fd, std::uint32_t baud) noexcept;
// Reads the tty's output speed back (termios2 c_ospeed). 0 on failure.
std::uint32_t get_tty_baud(int fd) noexcept;

}  // namespace hal::posix
