#include "payload/catalog/png.hpp"

#include <algorithm>
#include <array>

#include "payload/catalog/crc32.hpp"

namespace payload::catalog {
namespace {

void put_u32_be(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((v >> shift) & 0xFFu));
}

// length, type, data, CRC-32 of type and data.
void put_chunk(std::string& out, const char type[4], const std::string& data) {
  put_u32_be(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t from = out.size();
  out.append(type, 4);
  out += data;
  put_u32_be(out, crc32_update(0, out.data() + from, out.size() - from));
}

}  // namespace

std::string encode_grey_png(const GreyImageView& image) {
  if (image.data == nullptr || image.width == 0 || image.height == 0 || image.stride < image.width) return {};
  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_u32_be(ihdr, image.width);
  put_u32_be(ihdr, image.height);
  ihdr += std::string("\x08\x00\x00\x00\x00", 5);  // 8 bits, grey, deflate, filter method 0, no interlace
  put_chunk(out, "IHDR", ihdr);

  // The raw scanlines: a filter byte (0, none) before each row.
  std::string raw;
  raw.reserve(static_cast<std::size_t>(image.width + 1) * image.height);
  for (std::uint32_t v = 0; v < image.height; ++v) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(image.data + static_cast<std::size_t>(v) * image.stride), image.width);
  }
  // zlib: CMF 0x78 (deflate, 32 KiB window), FLG 0x01 (check bits: 0x7801 % 31 == 0), stored blocks, Adler-32.
  std::string z("\x78\x01", 2);
  std::size_t at = 0;
  do {
    const std::size_t n = std::min<std::size_t>(raw.size() - at, 65535);
    const bool last = at + n == raw.size();
    z.push_back(last ? '\x01' : '\x00');  // BFINAL, BTYPE 00 (stored)
    z.push_back(static_cast<char>(n & 0xFFu));
    z.push_back(static_cast<char>(n >> 8));
    z.push_back(static_cast<char>(~n & 0xFFu));
    z.push_back(static_cast<char>((~n >> 8) & 0xFFu));
    z.append(raw, at, n);
    at += n;
  } while (at < raw.size());
  std::uint32_t a = 1, b = 0;
  for (const char c : raw) {
    a = (a + static_cast<std::uint8_t>(c)) % 65521u;
    b = (b + a) % 65521u;
  }
  put_u32_be(z, (b << 16) | a);
  put_chunk(out, "IDAT", z);
  put_chunk(out, "IEND", {});
  return out;
}

}  // namespace payload::catalog
