#include "payload/catalog/pgm.hpp"

#include <cctype>
#include <charconv>
#include <cstdio>

namespace payload::catalog {

std::size_t pgm_header(std::uint32_t width, std::uint32_t height, char* out, std::size_t capacity) noexcept {
  const int n = std::snprintf(out, capacity, "P5\n%u %u\n255\n", width, height);
  if (n <= 0 || static_cast<std::size_t>(n) >= capacity) return 0;
  return static_cast<std::size_t>(n);
}

namespace {

// Skips whitespace and '#' comments, then reads one decimal number.
bool next_number(std::string_view bytes, std::size_t& at, std::uint32_t& value) {
  while (at < bytes.size()) {
    const char c = bytes[at];
    if (c == '#') {
      while (at < bytes.size() && bytes[at] != '\n') ++at;
    } else if (std::isspace(static_cast<unsigned char>(c)) != 0) {
      ++at;
    } else {
      break;
    }
  }
  const char* begin = bytes.data() + at;
  const auto r = std::from_chars(begin, bytes.data() + bytes.size(), value);
  if (r.ec != std::errc{} || r.ptr == begin) return false;
  at = static_cast<std::size_t>(r.ptr - bytes.data());
  return true;
}

}  // namespace

hal::kit::Result<PgmImage> parse_pgm(std::string_view bytes) {
  using hal::kit::Errc;
  using hal::kit::Error;
  if (bytes.size() < 2 || bytes[0] != 'P' || bytes[1] != '5') return Error(Errc::invalid_data, "not a binary PGM (no P5)");
  std::size_t at = 2;
  std::uint32_t w = 0, h = 0, maxval = 0;
  if (!next_number(bytes, at, w) || !next_number(bytes, at, h) || !next_number(bytes, at, maxval)) {
    return Error(Errc::invalid_data, "PGM header is cut or malformed");
  }
  if (maxval != 255) return Error(Errc::invalid_data, "PGM maxval is not 255 (only 8-bit grey is stored)");
  if (w == 0 || h == 0 || w > 65535 || h > 65535) return Error(Errc::invalid_data, "PGM size out of range");
  if (at >= bytes.size() || std::isspace(static_cast<unsigned char>(bytes[at])) == 0) {
    return Error(Errc::invalid_data, "PGM header does not end in one whitespace");
  }
  ++at;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  if (bytes.size() - at != n) return Error(Errc::invalid_data, "PGM pixel data is not width * height bytes");
  PgmImage img;
  img.width = w;
  img.height = h;
  img.pixels.assign(bytes.begin() + static_cast<std::ptrdiff_t>(at), bytes.end());
  return img;
}

}  // namespace payload::catalog
