#pragma once
// A serial device of the in-process world carried to another process over a
// pseudo-terminal: the bridge holds the host end of the device's cable (a
// hal::SerialPort, normally a SerialLink's host()) open as the driver would,
// and relays bytes both ways between it and the master of a pty whose slave
// the other process opens by a stable link path (like udev's
// /dev/serial/by-id names). For `mav-sim-world` (firmware/sim): the actual
// inspection-mav process on the simulated devices, on real time.
//
// step() is the relay, non-blocking in both directions: what is there moves,
// nothing waits. No byte is lost between the two ends: what the far side
// could not take (the pty's buffer full because the reader is slow, the
// link's queue full) stays in the bridge's own buffer, and the bridge reads
// no more from the near side than it can keep. Bytes are lost only where a
// real line loses them: the device's bytes while no process has the slave
// open (nobody listens; counted), and the pty's when the device vanishes.
//
// The device vanishing: when the host end reports kDisconnected (the world
// unplugged the device), the bridge hangs the pty up (the slave's reader sees
// the hang-up, the link path disappears) and opens the host end again at
// each later step; once that succeeds it makes a new pty behind the same link
// path, so the driver's reopen finds the device again. close() (the world
// stops) hangs up as well.
//
// Not thread-safe: one thread steps the world and its bridges. The buffers
// are allocated at construction; step() does not allocate.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/posix/serial/pty_pair.hpp"
#include "hal/serial_port.hpp"

namespace hal::sim {

struct PtyBridgeCounters {
  std::uint64_t to_device = 0;       // bytes from the pty into the host end
  std::uint64_t to_pty = 0;          // bytes from the host end into the pty
  std::uint64_t dropped_no_reader = 0;  // the device's bytes while no process had the slave open
  std::uint64_t dropped_hang_up = 0;    // held bytes dropped when the device vanished
  std::uint64_t held_max = 0;        // the most bytes held for either side at once
  std::uint64_t hang_ups = 0;        // the device vanished (the host end disconnected)
  std::uint64_t replugs = 0;         // the device came back on a new pty
  std::uint64_t peer_opens = 0;      // times a process opened the slave (connected after not)
  std::uint64_t errors = 0;          // pty or host errors other than the above
};

class PtyBridge {
 public:
  // host: the device's cable as the driver sees it, opened as host_path at
  // baud (the driver's own open). link_path: where the other process finds
  // the slave. capacity: bytes held per direction.
  PtyBridge(SerialPort& host, std::string host_path, std::uint32_t baud, std::string link_path,
            std::size_t capacity = 16384);
  ~PtyBridge();
  PtyBridge(const PtyBridge&) = delete;
  PtyBridge& operator=(const PtyBridge&) = delete;

  // Opens the host end and creates the pty and its link. Returns 0 or an
  // errno (the host end's, or the pty's).
  int open();
  // The device goes away: the pty is hung up (the link removed), the host end closed.
  void close() noexcept;
  // Relays what can move, both ways; never waits.
  void step() noexcept;

  bool up() const noexcept { return pty_.is_open(); }
  bool peer_connected() const noexcept { return peer_; }
  const std::string& link_path() const noexcept { return link_path_; }
  const std::string& slave_path() const noexcept { return pty_.slave_path(); }
  const PtyBridgeCounters& counters() const noexcept { return counters_; }
  std::size_t held_to_device() const noexcept { return to_device_.size; }
  std::size_t held_to_pty() const noexcept { return to_pty_.size; }

 private:
  // Bytes held for one side, oldest first.
  struct Held {
    std::vector<std::uint8_t> bytes;
    std::size_t head = 0, size = 0;
    std::size_t room() const noexcept { return bytes.size() - size; }
    // The longest run of free space after the held bytes.
    std::uint8_t* tail_span(std::size_t& n) noexcept;
    // The longest run of held bytes from the oldest.
    const std::uint8_t* head_span(std::size_t& n) const noexcept;
    void appended(std::size_t n) noexcept { size += n; }
    void consumed(std::size_t n) noexcept {
      head = (head + n) % bytes.size();
      size -= n;
      if (size == 0) head = 0;
    }
    void clear() noexcept { head = size = 0; }
  };

  void hang_up() noexcept;
  void try_replug() noexcept;
  void relay_to_device() noexcept;
  void relay_to_pty() noexcept;

  SerialPort& host_;
  std::string host_path_;
  std::uint32_t baud_;
  std::string link_path_;
  posix::PtyPair pty_;
  Held to_device_, to_pty_;
  bool host_down_ = false;  // the host end disconnected: waiting for the device to come back
  bool peer_ = false;
  PtyBridgeCounters counters_;
};

}  // namespace hal::sim
