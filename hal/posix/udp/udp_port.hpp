#pragma once
// hal::DatagramPort over a UDP/IPv4 socket: non-blocking (O_NONBLOCK; every
// call returns at once), bound to a local port (0: the kernel picks one; see
// local_port()), sending with sendto() to the peer. The peer is the one given
// to open(), or else the source of the first datagram received, kept from
// then on; datagrams from other sources are still returned (and counted as
// foreign) but do not move the peer. Every failure is counted by reason.
//
// MAVLink's convention: the vehicle sends to the ground station's port 14550
// (kGroundStationPort), the default when a peer is given without a port.
#include <array>
#include <cstdint>

#include "hal/datagram_port.hpp"

namespace hal::posix {

inline constexpr std::uint16_t kGroundStationPort = 14550;

// "A.B.C.D" or "A.B.C.D:PORT" (numeric only: no name look-up, which could
// block) into an address; a missing port is default_port. False (and `out`
// untouched) on anything else, a port of 0 or above 65535 included.
bool parse_udp_address(const char* text, DatagramAddress& out, std::uint16_t default_port = kGroundStationPort) noexcept;

struct UdpConfig {
  DatagramAddress local{};  // address (0: any) and port (0: any free one) to bind
  DatagramAddress peer{};   // port 0: none; learnt from the first datagram
};

class UdpPort final : public DatagramPort {
 public:
  UdpPort() noexcept = default;
  ~UdpPort() override { close(); }
  UdpPort(const UdpPort&) = delete;
  UdpPort& operator=(const UdpPort&) = delete;

  // Opens and binds (closing first if open). kSocketFailed, kBindFailed, kBadAddress.
  DatagramResult open(const UdpConfig& config) noexcept;
  void close() noexcept;

  DatagramResult send(const std::uint8_t* data, std::size_t n) noexcept override;
  DatagramResult receive(std::uint8_t* buffer, std::size_t capacity) noexcept override;
  bool has_peer() const noexcept override { return peer_.port != 0; }
  DatagramAddress peer() const noexcept override { return peer_; }
  bool is_open() const noexcept override { return fd_ >= 0; }
  // The port bound to (the kernel's choice when 0 was asked for).
  std::uint16_t local_port() const noexcept { return local_port_; }
  bool peer_learnt() const noexcept { return learnt_; }

  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t received() const noexcept { return received_; }
  std::uint64_t foreign() const noexcept { return foreign_; }  // received from another source than the peer
  // Failures by reason (kWouldBlock on receive is "nothing there", not counted).
  std::uint64_t errors(DatagramError e) const noexcept { return errors_[static_cast<std::size_t>(e)]; }

 private:
  DatagramResult fail(DatagramError e, int err) noexcept;

  int fd_ = -1;
  std::uint16_t local_port_ = 0;
  DatagramAddress peer_{};
  bool learnt_ = false;
  std::uint64_t sent_ = 0, received_ = 0, foreign_ = 0;
  std::array<std::uint64_t, kDatagramErrorCount> errors_{};
};

}  // namespace hal::posix
