#pragma once
// Binary PGM (P5, maxval 255): the catalog's lossless image file. The static
// i686 OpenCV has no image codecs (toolchain/build-thirdparty builds neither
// imgcodecs nor libpng), and a PGM is a 15-byte header before the raw
// pixels: written straight from the frame, no encoder, readable by any
// image tool (and by OpenCV on the workstation).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "hal/kit/result.hpp"

namespace payload::catalog {

inline constexpr std::size_t kPgmHeaderCapacity = 32;

// Writes "P5\n<w> <h>\n255\n" into out; returns its length (0 if it does not fit).
std::size_t pgm_header(std::uint32_t width, std::uint32_t height, char* out, std::size_t capacity) noexcept;

struct PgmImage {
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // width * height, rows packed
};

// Parses a whole P5 file with maxval 255 (what pgm_header writes, and the
// same with comments or other whitespace).
hal::kit::Result<PgmImage> parse_pgm(std::string_view bytes);

}  // namespace payload::catalog
