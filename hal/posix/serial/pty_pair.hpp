#pragma once
// A pseudo-terminal pair for tests and device emulators: the emulator keeps the
// master side, the driver opens the slave path as if it were the device's tty.
//
// With a link path, the slave is also reachable through a symbolic link that
// stays the same across hang_up()/open() (like udev's /dev/serial/by-id
// names), so a driver can reopen "the same device" after it vanished and
// came back on a new /dev/pts number.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hal/time.hpp"

namespace hal::posix {

class PtyPair {
 public:
  PtyPair() = default;
  ~PtyPair();
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  // Creates the pair (raw mode, non-blocking master) and, if link_path is not
  // empty, points link_path at the slave. Returns 0 or an errno.
  int open(const std::string& link_path = {});
  // The device vanishes: the master is closed (the slave's reader sees a
  // hang-up: EIO or end of file) and the link is removed.
  void hang_up();
  bool is_open() const noexcept { return master_ >= 0; }

  int master_fd() const noexcept { return master_; }
  const std::string& slave_path() const noexcept { return slave_path_; }
  // What a driver should open: the link if there is one, else the slave path.
  const std::string& path() const noexcept { return link_path_.empty() ? slave_path_ : link_path_; }

  // True while some process holds the slave open (poll on the master reports
  // no hang-up).
  bool peer_connected() const noexcept;
  // Master-side I/O. read_some waits up to timeout; returns bytes read, 0 on
  // timeout or when no peer is connected (it then sleeps out the timeout),
  // -1 when the master is closed.
  long read_some(std::uint8_t* buffer, std::size_t capacity, TimeNs timeout) noexcept;
  // Writes everything (waiting while the pty buffer is full, up to timeout).
  // Returns false if not all of it could be written.
  bool write_all(const std::uint8_t* data, std::size_t n, TimeNs timeout) noexcept;
  bool write_all(const char* text, std::size_t n, TimeNs timeout) noexcept {
    return write_all(reinterpret_cast<const std::uint8_t*>(text), n, timeout);
  }

 private:
  int master_ = -1;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace hal::posix
