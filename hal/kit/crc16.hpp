#pragma once
// CRC-16 with the reflected CCITT polynomial (0x8408), one byte at a time:
// avr-libc's _crc_ccitt_update, which the AscTec LL link uses with seed
// 0x00FF, and MAVLink's crc_accumulate (X.25, CRC-16/MCRF4XX) with seed
// 0xFFFF. Check: "123456789" from 0xFFFF gives 0x6F91.
#include <cstdint>

namespace hal::kit {

constexpr std::uint16_t crc16_ccitt_reflected_update(std::uint16_t crc, std::uint8_t byte) noexcept {
  crc = static_cast<std::uint16_t>(crc ^ byte);
  for (int i = 0; i < 8; ++i) {
    crc = (crc & 1u) != 0 ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408u) : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

}  // namespace hal::kit
