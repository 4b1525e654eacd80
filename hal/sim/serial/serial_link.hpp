#pragma once
// A serial cable in one process: host() is the hal::SerialPort a driver opens
// by `path`, device() is the DeviceSerial an emulator talks through. For
// lockstep simulation on a virtual clock: nothing ever waits (a read with a
// timeout returns kTimeout at once when no byte is due: a timeout is a poll),
// and when a baud rate is given each byte arrives one byte time (10 bits)
// after the previous one, so frames take as long on the wire as on the
// vehicle. Byte arrival times are computed from the clock, so a run is
// deterministic.
//
// Not thread-safe: one thread steps both ends (the simulation loop). Fixed
// buffers, allocated at construction: no read or write allocates. A write
// that does not fit the other side's buffer moves what fits and reports
// kTimeout (host) or false (device); bytes that a device writes while no host
// has the port open are lost, as on a USB device nobody listens to.
//
// Unplugging loses the bytes in flight; the host's open port then reports
// kDisconnected until it is closed, and open() fails (ENOENT) until plug().
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/clock.hpp"
#include "hal/serial_port.hpp"
#include "hal/sim/serial/device_serial.hpp"

namespace hal::sim {

class SerialLink {
 public:
  // baud 0: bytes arrive at the instant they were written. The device starts
  // plugged in.
  SerialLink(const Clock& clock, std::string path, std::uint32_t baud = 0, std::size_t capacity = 16384);
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  SerialPort& host() noexcept { return host_; }
  DeviceSerial& device() noexcept { return device_; }
  const std::string& path() const noexcept { return path_; }
  TimeNs byte_time() const noexcept { return byte_time_; }

  std::uint64_t bytes_to_host() const noexcept { return to_host_.moved; }
  std::uint64_t bytes_to_device() const noexcept { return to_device_.moved; }
  std::uint64_t bytes_lost() const noexcept { return to_host_.lost + to_device_.lost; }

 private:
  // Bytes in flight one way, each with the time it reaches the far end.
  struct Queue {
    std::vector<std::uint8_t> bytes;
    std::vector<TimeNs> due;
    std::size_t head = 0, size = 0;
    TimeNs last_due = 0;
    std::uint64_t moved = 0, lost = 0;
    std::size_t push(const std::uint8_t* data, std::size_t n, TimeNs now, TimeNs byte_time) noexcept;
    std::size_t pop_due(std::uint8_t* out, std::size_t capacity, TimeNs now) noexcept;
    void clear() noexcept {
      lost += size;
      head = size = 0;
    }
  };

  class Host final : public SerialPort {
   public:
    explicit Host(SerialLink& l) noexcept : link_(l) {}
    SerialResult open(const char* path, std::uint32_t baud) noexcept override;
    SerialResult read(std::uint8_t* buffer, std::size_t capacity, TimeNs timeout) noexcept override;
    SerialResult write_all(const std::uint8_t* data, std::size_t n, TimeNs timeout) noexcept override;
    void discard_input() noexcept override { link_.to_host_.clear(); }
    void close() noexcept override;
    bool is_open() const noexcept override { return link_.host_open_; }

   private:
    SerialLink& link_;
  };

  class Device final : public DeviceSerial {
   public:
    explicit Device(SerialLink& l) noexcept : link_(l) {}
    int plug() noexcept override;
    void unplug() noexcept override;
    bool plugged() const noexcept override { return link_.plugged_; }
    long read(std::uint8_t* buffer, std::size_t capacity, TimeNs wait) noexcept override;
    bool write(const std::uint8_t* data, std::size_t n) noexcept override;

   private:
    SerialLink& link_;
  };

  const Clock& clock_;
  std::string path_;
  TimeNs byte_time_ = 0;
  Queue to_host_, to_device_;
  bool plugged_ = true;
  bool host_open_ = false;
  bool host_lost_ = false;  // unplugged while the host had the port open
  Host host_{*this};
  Device device_{*this};
};

}  // namespace hal::sim
