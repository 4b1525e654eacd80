#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <fstream>
#include <string>

#include "firmware/ground_link/key_file.hpp"

namespace {
std::string write_key(const char* tag, const std::string& text, mode_t mode) {
  const std::string path = std::string("/tmp/mav_key_test_") + tag + "_" + std::to_string(::getpid());
  std::ofstream(path) << text;
  ::chmod(path.c_str(), mode);
  return path;
}
const std::string kHex = "000102030405060708090a0b0c0d0e0f101112131415161718191A1B1C1D1E1F";
}  // namespace

TEST_CASE("a key file of 64 hex digits, private to its owner, gives the key") {
  const std::string p = write_key("good", kHex + "\n", 0600);
  drivers::mavlink::SigningKey k{};
  std::string err;
  REQUIRE(firmware::read_signing_key_file(p, k, err));
  for (std::size_t i = 0; i < k.size(); ++i) CHECK(k[i] == i);
  ::unlink(p.c_str());
}

TEST_CASE("a key file group or others may read is refused with the mode and the fix") {
  for (mode_t m : {0640, 0604, 0660}) {
    const std::string p = write_key("open", kHex, m);
    drivers::mavlink::SigningKey k{};
    k.fill(7);
    std::string err;
    CHECK_FALSE(firmware::read_signing_key_file(p, k, err));
    CHECK(err.find("readable by group or others") != std::string::npos);
    CHECK(err.find("chmod 600") != std::string::npos);
    CHECK(k[0] == 7);  // untouched
    ::unlink(p.c_str());
  }
}

TEST_CASE("a key file that is not 64 hex digits, or missing, is refused") {
  drivers::mavlink::SigningKey k{};
  std::string err;
  for (const std::string& bad : {kHex.substr(0, 62), kHex + "00", kHex.substr(0, 63) + "g", kHex + " junk", std::string()}) {
    const std::string p = write_key("bad", bad, 0600);
    CHECK_FALSE(firmware::read_signing_key_file(p, k, err));
    CHECK(err.find("64 hexadecimal digits") != std::string::npos);
    ::unlink(p.c_str());
  }
  CHECK_FALSE(firmware::read_signing_key_file("/nonexistent/key", k, err));
  CHECK(err.find("No such file") != std::string::npos);
}
