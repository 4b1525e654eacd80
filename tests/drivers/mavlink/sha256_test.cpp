// SHA-256 against the FIPS 180-4 examples (NIST CSRC "Examples with
// intermediate values": abc, the 448- and 896-bit messages, one million 'a')
// and padding boundaries (lengths 55-120, digests from Python's hashlib).
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "drivers/mavlink/sha256.hpp"

using drivers::mavlink::Sha256;

namespace {
std::string hex(const Sha256::Digest& d) {
  std::string s;
  char b[3];
  for (std::uint8_t v : d) {
    std::snprintf(b, sizeof b, "%02x", v);
    s += b;
  }
  return s;
}
std::string sha(const std::string& m) {
  return hex(Sha256::of(reinterpret_cast<const std::uint8_t*>(m.data()), m.size()));
}
}  // namespace

TEST_CASE("SHA-256 gives the FIPS 180-4 digests of the standard's example messages") {
  CHECK(sha("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(sha("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu") ==
        "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST_CASE("SHA-256 of one million 'a' fed in uneven pieces is the standard's digest") {
  const std::vector<std::uint8_t> a(1000000, 'a');
  Sha256 h;
  std::size_t done = 0;
  for (std::size_t piece = 1; done < a.size(); piece = piece * 3 % 1000 + 1) {
    const std::size_t n = std::min(piece, a.size() - done);
    h.update(a.data() + done, n);
    done += n;
  }
  CHECK(hex(h.finish()) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // finish() leaves the hasher ready for the next message.
  CHECK(hex(h.finish()) == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST_CASE("SHA-256 pads messages that end at or near a block boundary correctly") {
  CHECK(sha(std::string(55, 'a')) == "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  CHECK(sha(std::string(56, 'a')) == "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  CHECK(sha(std::string(63, 'a')) == "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34");
  CHECK(sha(std::string(64, 'a')) == "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
  CHECK(sha(std::string(119, 'a')) == "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb");
  CHECK(sha(std::string(120, 'a')) == "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c");
}
