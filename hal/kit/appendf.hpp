#pragma once
// printf onto the end of a std::string, whole however long the result (a
// report, a status line built after the flight; it allocates, so not for a
// loop body).
#include <cstdarg>
#include <cstdio>
#include <string>

namespace hal::kit {

inline void appendf(std::string& out, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
inline void appendf(std::string& out, const char* fmt, ...) {
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  if (static_cast<std::size_t>(n) < sizeof buf) {
    out.append(buf, static_cast<std::size_t>(n));
    return;
  }
  std::string big(static_cast<std::size_t>(n) + 1, '\0');
  va_start(ap, fmt);
  std::vsnprintf(big.data(), big.size(), fmt, ap);
  va_end(ap);
  big.resize(static_cast<std::size_t>(n));
  out += big;
}

}  // namespace hal::kit
