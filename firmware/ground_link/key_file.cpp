#include "firmware/ground_link/key_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace firmware {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

}  // namespace

bool read_signing_key_file(const std::string& path, drivers::mavlink::SigningKey& key, std::string& error) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    error = path + ": not a regular file";
    return false;
  }
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    error = path + ": readable by group or others (mode " + mode + "): chmod 600 it";
    return false;
  }
  char buf[256];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  ::close(fd);
  if (n < 0) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  std::size_t i = 0, len = static_cast<std::size_t>(n);
  while (i < len && is_space(buf[i])) ++i;
  std::size_t digits = 0;
  drivers::mavlink::SigningKey k{};
  for (; i < len && !is_space(buf[i]); ++i, ++digits) {
    const int v = hex_value(buf[i]);
    if (v < 0 || digits >= 64) {
      error = path + ": the key must be 64 hexadecimal digits";
      return false;
    }
    k[digits / 2] = static_cast<std::uint8_t>(digits % 2 == 0 ? v << 4 : k[digits / 2] | v);
  }
  while (i < len && is_space(buf[i])) ++i;
  if (digits != 64 || i != len) {
    error = path + ": the key must be 64 hexadecimal digits";
    return false;
  }
  key = k;
  return true;
}

}  // namespace firmware
