#pragma once
// A hal::DatagramPort over a hal::SerialPort: the base-station link (issue
// 13) on a serial radio (a SiK/3DR telemetry pair, 57600 baud by default) as
// well as on UDP. A byte stream has no datagrams: each receive() hands over
// what the port holds now (a polling read, never a wait), which may start or
// end inside a frame; the reader runs its decoder in stream mode
// (GroundLinkConfig::datagram_boundaries = false, no flush per read), which
// resynchronises on the next start byte after noise or a lost byte.
//
// Each send() is one frame, written at once (never waiting) and paced at the
// line's rate: a credit of baud/10 bytes a second (8N1), at most `burst`
// bytes saved up. A frame larger than the credit left is dropped whole
// (kWouldBlock, counted in paced_drops), never cut: a line asked for more
// than it carries then still carries whole frames, not a stream of heads of
// frames. (burst should stay below the port's transmit buffer: a tty's is
// 4 KiB.) Should the port still take only part of a frame, the rest is lost
// (short_writes) and the far decoder sees one cut frame.
//
// The port is opened by the caller (PosixSerialPort on the vehicle, the sim
// SerialLink's host() in tests); a port that went away (kDisconnected: a USB
// radio unplugged) reads and writes kIo, counted, until the caller reopens it.
//
// Or until this port does, given reopen(path, baud): a port that went away
// (kDisconnected, or found not open) is closed (counted in losses) and
// opened again by receive() at most once a reopen_period (reopen_attempts),
// until an open succeeds (reopens): the radio plugged back in, its node
// there again. Meanwhile sends and receives fail kNotOpen at once, touching
// no device. An open is a non-blocking open(2) and its termios set-up (the
// posix port's O_NONBLOCK), so the caller's step stays as short as before;
// the path is kept from set-up (no allocation after it).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <utility>

#include "hal/clock.hpp"
#include "hal/datagram_port.hpp"
#include "hal/serial_port.hpp"

namespace hal {

inline constexpr std::uint32_t kDefaultRadioBaud = 57600;

struct SerialStreamCounters {
  std::uint64_t reads = 0, bytes_in = 0;  // reads that brought bytes
  std::uint64_t writes = 0, bytes_out = 0;
  std::uint64_t paced_drops = 0, bytes_paced = 0;  // whole frames beyond the line's rate: not written
  std::uint64_t short_writes = 0;  // the port took only part of a frame (or none): the rest is lost
  std::uint64_t bytes_lost_out = 0;
  std::uint64_t errors = 0;         // disconnected, not open, or any other I/O failure
  // With reopen(): the port went away and was closed; opens tried while it was gone; opens that succeeded.
  std::uint64_t losses = 0, reopen_attempts = 0, reopens = 0;
};

class SerialStreamPort final : public DatagramPort {
 public:
  // baud 0: no pacing (every frame is handed to the port).
  SerialStreamPort(SerialPort& port, const Clock& clock, std::uint32_t baud, std::size_t burst = 512) noexcept
      : port_(port), clock_(clock), bytes_per_s_(baud / 10.0), burst_(static_cast<double>(burst)),
        credit_(static_cast<double>(burst)), last_(clock.now()) {}

  // Reopen the port at `path` and `baud` when it goes away, at most once per period (see the header).
  void reopen(std::string path, std::uint32_t baud, TimeNs period = kNsPerS) {
    path_ = std::move(path);
    reopen_baud_ = baud;
    reopen_period_ = period;
    reopen_ = true;
  }
  // The port went away and is not open again yet (only with reopen()).
  bool lost() const noexcept { return lost_; }
  // How long the last outage lasted (0 before the first reopen).
  TimeNs last_outage() const noexcept { return last_outage_; }

  DatagramResult send(const std::uint8_t* data, std::size_t n) noexcept override {
    DatagramResult r;
    if (lost_) {
      ++c_.errors;
      r.error = DatagramError::not_open;
      return r;
    }
    if (bytes_per_s_ > 0) {
      const TimeNs now = clock_.now();
      if (now > last_) credit_ += static_cast<double>(now - last_) * 1e-9 * bytes_per_s_;
      last_ = now;
      if (credit_ > burst_) credit_ = burst_;
      if (static_cast<double>(n) > credit_) {
        ++c_.paced_drops;
        c_.bytes_paced += n;
        r.error = DatagramError::would_block;
        return r;
      }
      credit_ -= static_cast<double>(n);
    }
    const SerialResult w = port_.write_all(data, n, 0);
    c_.bytes_out += w.bytes;
    if (w.ok()) {
      ++c_.writes;
      r.bytes = w.bytes;
      return r;
    }
    r.bytes = w.bytes;
    r.sys_errno = w.sys_errno;
    if (w.error == SerialError::timeout) {
      ++c_.short_writes;
      c_.bytes_lost_out += n - w.bytes;
      r.error = DatagramError::would_block;
    } else {
      ++c_.errors;
      r.error = w.error == SerialError::not_open ? DatagramError::not_open : DatagramError::io;
      went_away(w.error);
    }
    return r;
  }

  DatagramResult receive(std::uint8_t* buffer, std::size_t capacity) noexcept override {
    DatagramResult r;
    if (lost_ && !try_reopen()) {
      r.error = DatagramError::not_open;
      return r;
    }
    const SerialResult s = port_.read(buffer, capacity, 0);
    if (s.ok() && s.bytes > 0) {
      ++c_.reads;
      c_.bytes_in += s.bytes;
      r.bytes = s.bytes;
      return r;
    }
    if (s.ok() || s.error == SerialError::timeout) {
      r.error = DatagramError::would_block;  // nothing there now
      return r;
    }
    ++c_.errors;
    r.sys_errno = s.sys_errno;
    r.error = s.error == SerialError::not_open ? DatagramError::not_open : DatagramError::io;
    went_away(s.error);
    return r;
  }

  // A serial line has one peer: the radio at its other end.
  bool has_peer() const noexcept override { return port_.is_open(); }
  DatagramAddress peer() const noexcept override { return {}; }
  bool is_open() const noexcept override { return port_.is_open(); }

  const SerialStreamCounters& counters() const noexcept { return c_; }

 private:
  // A failure that means the device is gone: close it and reopen from the next receive() on.
  void went_away(SerialError e) noexcept {
    if (!reopen_ || (e != SerialError::disconnected && e != SerialError::not_open)) return;
    port_.close();
    lost_ = true;
    lost_at_ = clock_.now();
    next_open_ = lost_at_;  // the first attempt at the next receive(), then once a period
    ++c_.losses;
  }
  // One open attempt when due; true when the port is open again.
  bool try_reopen() noexcept {
    const TimeNs now = clock_.now();
    if (now < next_open_) return false;
    next_open_ = now + reopen_period_;
    ++c_.reopen_attempts;
    if (!port_.open(path_.c_str(), reopen_baud_).ok()) return false;
    lost_ = false;
    last_outage_ = now - lost_at_;
    credit_ = burst_;  // a fresh line
    last_ = now;
    ++c_.reopens;
    return true;
  }

  SerialPort& port_;
  const Clock& clock_;
  double bytes_per_s_;
  double burst_, credit_;
  TimeNs last_;
  SerialStreamCounters c_;
  bool reopen_ = false, lost_ = false;
  std::string path_;
  std::uint32_t reopen_baud_ = 0;
  TimeNs reopen_period_ = kNsPerS, next_open_ = 0, lost_at_ = 0, last_outage_ = 0;
};

// "PATH[:BAUD]" (what follows "serial:" in inspection-mav --gcs): the device
// path and the baud rate (default kDefaultRadioBaud). A last ':' followed by
// digits only is the rate; any other ':' belongs to the path. False, with why,
// for an empty path or a rate that is 0 or above 4000000.
inline bool parse_serial_spec(const std::string& spec, std::string& path, std::uint32_t& baud, std::string& why) {
  path = spec;
  baud = kDefaultRadioBaud;
  const std::size_t colon = spec.rfind(':');
  if (colon != std::string::npos) {
    const std::string rate = spec.substr(colon + 1);
    bool digits = !rate.empty() && rate.size() <= 8;
    for (const char ch : rate) digits = digits && ch >= '0' && ch <= '9';
    if (digits) {
      const unsigned long v = std::strtoul(rate.c_str(), nullptr, 10);
      if (v == 0 || v > 4000000) {
        why = "baud rate " + rate + " outside 1..4000000";
        return false;
      }
      baud = static_cast<std::uint32_t>(v);
      path = spec.substr(0, colon);
    }
  }
  if (path.empty()) {
    why = "no device path";
    return false;
  }
  return true;
}

}  // namespace hal
