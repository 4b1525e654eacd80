#pragma once
// Numbers from the command line and from text files, strictly: the whole
// text must be the number ("12abc", "", " 3" and "nan" are refused), in
// range, finite. No locale, no exception, no allocation.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>
#include <system_error>

namespace hal::kit {

inline std::optional<double> parse_double(std::string_view text) noexcept {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (r.ec != std::errc{} || r.ptr != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

// A non-negative integer (a count, a seed), without sign or fraction.
inline std::optional<std::uint64_t> parse_count(std::string_view text) noexcept {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (r.ec != std::errc{} || r.ptr != end) return std::nullopt;
  return v;
}

}  // namespace hal::kit
