#pragma once
// A datagram port: what the base-station link (MAVLink over UDP, issue 13)
// talks through. Each send() is one datagram to the peer, each receive() one
// datagram from anyone; nothing ever waits (the endpoint is stepped from a
// fixed-rate loop). Backends: UDP over IPv4 on the vehicle (hal/posix/udp),
// and any in-process pair a test or simulation builds.
//
// The peer is where datagrams go: configured at open, or, when none is, the
// source of the first datagram received (a ground station that speaks first).
// No exceptions: every call returns a DatagramResult with the reason and the
// errno; the backend counts each reason.
#include <cstddef>
#include <cstdint>

namespace hal {

enum class DatagramError : std::uint8_t {
  none = 0,
  not_open,       // call on a closed port
  bad_address,    // an address that cannot be used (port 0 as a peer, unparsable text)
  socket_failed,  // socket() or its options failed
  bind_failed,    // the local port is taken (EADDRINUSE) or not ours (EACCES)
  no_peer,        // send with no peer configured and none heard from yet
  would_block,    // receive: nothing there; send: the socket's queue is full (the datagram is dropped)
  too_big,        // send: larger than a datagram may be (EMSGSIZE)
  truncated,     // receive: the datagram was larger than the buffer (it is dropped)
  unreachable,   // the network or the peer's port is unreachable (ENETUNREACH, ECONNREFUSED, ...)
  io,            // any other system error
  count
};
inline constexpr std::size_t kDatagramErrorCount = static_cast<std::size_t>(DatagramError::count);

constexpr const char* to_string(DatagramError e) noexcept {
  switch (e) {
    case DatagramError::none: return "none";
    case DatagramError::not_open: return "not open";
    case DatagramError::bad_address: return "bad address";
    case DatagramError::socket_failed: return "socket failed";
    case DatagramError::bind_failed: return "bind failed";
    case DatagramError::no_peer: return "no peer";
    case DatagramError::would_block: return "would block";
    case DatagramError::too_big: return "too big";
    case DatagramError::truncated: return "truncated";
    case DatagramError::unreachable: return "unreachable";
    case DatagramError::io: return "i/o error";
    case DatagramError::count: break;
  }
  return "?";
}

// An IPv4 address and port, both in host byte order (127.0.0.1 is 0x7F000001).
struct DatagramAddress {
  std::uint32_t ipv4 = 0;
  std::uint16_t port = 0;
  friend bool operator==(const DatagramAddress&, const DatagramAddress&) = default;
};

struct DatagramResult {
  std::size_t bytes = 0;          // bytes sent or received
  DatagramError error = DatagramError::none;
  int sys_errno = 0;              // errno of the failing call, 0 when none
  DatagramAddress from{};         // receive: the datagram's source
  bool ok() const noexcept { return error == DatagramError::none; }
};

class DatagramPort {
 public:
  virtual ~DatagramPort() = default;
  // One datagram to the peer, never waiting.
  virtual DatagramResult send(const std::uint8_t* data, std::size_t n) noexcept = 0;
  // One datagram into buffer if one is there (else kWouldBlock), never waiting.
  virtual DatagramResult receive(std::uint8_t* buffer, std::size_t capacity) noexcept = 0;
  virtual bool has_peer() const noexcept = 0;
  virtual DatagramAddress peer() const noexcept = 0;
  virtual bool is_open() const noexcept = 0;
};

}  // namespace hal
