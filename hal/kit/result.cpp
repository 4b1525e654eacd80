#include "hal/kit/result.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace hal::kit {

const char* to_string(Errc e) noexcept {
  switch (e) {
    case Errc::invalid_argument: return "invalid argument";
    case Errc::invalid_data: return "invalid data";
    case Errc::not_found: return "not found";
    case Errc::io: return "i/o error";
    case Errc::unavailable: return "unavailable";
    case Errc::timeout: return "timeout";
    case Errc::failed_precondition: return "failed precondition";
    case Errc::internal: return "internal error";
  }
  return "?";
}

Error system_call_error(Errc code, std::string_view where, const char* what, int err) noexcept {
  char reason[96];
  std::snprintf(reason, sizeof reason, "%s: %s", what, std::strerror(err));
  return Error(code, where, 0, reason);
}

Error::Error(Errc code, std::string_view where, int line, std::string_view reason) noexcept
    : code_(code), line_(line) {
  // The reason comes first in the budget; the place is cut from its front
  // (a path's end names the file).
  char line_text[16] = "";
  if (!where.empty()) {
    if (line > 0) {
      std::snprintf(line_text, sizeof line_text, ":%d: ", line);
    } else {
      std::memcpy(line_text, ": ", 3);
    }
  }
  const std::size_t sep = std::strlen(line_text);
  constexpr std::string_view kCut = "...";
  const bool reason_cut = reason.size() > kCapacity - sep;
  if (reason_cut) reason = reason.substr(0, kCapacity - sep);
  std::size_t room = kCapacity - sep - reason.size();
  std::size_t n = 0;
  if (!where.empty()) {
    if (where.size() > room) {
      const std::size_t keep = room > kCut.size() ? room - kCut.size() : 0;
      std::memcpy(text_, kCut.data(), std::min(room, kCut.size()));
      n = std::min(room, kCut.size());
      where = where.substr(where.size() - keep);
    }
    std::memcpy(text_ + n, where.data(), where.size());
    n += where.size();
    where_len_ = static_cast<std::uint8_t>(n);
    std::memcpy(text_ + n, line_text, sep);
    n += sep;
  }
  reason_at_ = static_cast<std::uint8_t>(n);
  std::memcpy(text_ + n, reason.data(), reason.size());
  n += reason.size();
  if (reason_cut && reason.size() >= kCut.size()) {  // mark the cut at the reason's end
    std::memcpy(text_ + n - kCut.size(), kCut.data(), kCut.size());
  }
  text_[n] = '\0';
  len_ = static_cast<std::uint8_t>(n);
}

namespace detail {
void bad_result_access(const Error* e) noexcept {
  if (e != nullptr) {
    std::fprintf(stderr, "hal::kit::Result: value() of an error: %s\n", e->c_str());
  } else {
    std::fprintf(stderr, "hal::kit::Result: error() of a success\n");
  }
  std::abort();
}
}  // namespace detail

}  // namespace hal::kit
