#pragma once
// SHA-256 (FIPS 180-4), small and allocation-free, for MAVLink message
// signing. Streaming: update() any number of times, then finish().
#include <array>
#include <cstddef>
#include <cstdint>

namespace drivers::mavlink {

class Sha256 {
 public:
  static constexpr std::size_t kDigestSize = 32;
  using Digest = std::array<std::uint8_t, kDigestSize>;

  Sha256() noexcept { reset(); }
  void reset() noexcept;
  void update(const std::uint8_t* data, std::size_t n) noexcept;
  // Pads, returns the digest and resets the state for the next message.
  Digest finish() noexcept;

  static Digest of(const std::uint8_t* data, std::size_t n) noexcept {
    Sha256 h;
    h.update(data, n);
    return h.finish();
  }

 private:
  void block(const std::uint8_t* p) noexcept;
  std::array<std::uint32_t, 8> state_{};
  std::array<std::uint8_t, 64> buf_{};
  std::size_t used_ = 0;     // bytes in buf_
  std::uint64_t total_ = 0;  // bytes hashed so far
};

}  // namespace drivers::mavlink
