#pragma once
// CRC-32 (IEEE 802.3, the one of zlib, PNG and `gzip -l`): the catalog's
// checksum of each image file's bytes. Incremental: crc32_update(crc32_update(0, a), b)
// equals the CRC of a followed by b.
#include <cstddef>
#include <cstdint>

namespace payload::catalog {

std::uint32_t crc32_update(std::uint32_t crc, const void* data, std::size_t size) noexcept;

}  // namespace payload::catalog
