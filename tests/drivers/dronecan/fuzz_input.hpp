#pragma once
// The byte format the DroneCAN fuzz target reads, shared with the seed
// generator. First byte: 0 = a stream of CAN frames, else = one payload for
// every message decoder. A frame record: u32 id (little-endian), u8 flags
// (bits 0-3 length, bit 4 standard id, bit 5 remote), the data bytes, u8
// milliseconds since the previous frame.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "hal/can_bus.hpp"

namespace fuzz_dronecan {

inline void append_frame(std::vector<std::uint8_t>& out, const hal::CanFrame& f, std::uint8_t delta_ms) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(f.id >> (8 * i)));
  out.push_back(static_cast<std::uint8_t>((f.len & 0x0F) | (f.extended ? 0 : 0x10) | (f.remote ? 0x20 : 0)));
  for (std::size_t i = 0; i < f.len; ++i) out.push_back(f.data[i]);
  out.push_back(delta_ms);
}

// Reads the next record at *pos; false at the end of the input.
inline bool next_frame(const std::uint8_t* data, std::size_t size, std::size_t& pos, hal::CanFrame& f,
                       hal::TimeNs& t) {
  if (pos + 5 > size) return false;
  f = hal::CanFrame{};
  f.id = static_cast<std::uint32_t>(data[pos]) | (static_cast<std::uint32_t>(data[pos + 1]) << 8) |
         (static_cast<std::uint32_t>(data[pos + 2]) << 16) | (static_cast<std::uint32_t>(data[pos + 3]) << 24);
  const std::uint8_t flags = data[pos + 4];
  pos += 5;
  f.extended = (flags & 0x10) == 0;
  f.remote = (flags & 0x20) != 0;
  f.id &= f.extended ? hal::kCanExtendedIdMask : hal::kCanStandardIdMask;
  std::size_t len = flags & 0x0F;
  if (len > 8) len = 8;
  if (pos + len > size) len = size - pos;
  f.len = static_cast<std::uint8_t>(len);
  for (std::size_t i = 0; i < len; ++i) f.data[i] = data[pos + i];
  pos += len;
  if (pos < size) t += static_cast<hal::TimeNs>(data[pos++]) * hal::kNsPerMs;
  f.timestamp = t;
  return true;
}

}  // namespace fuzz_dronecan
