#include "hal/replay/text_table.hpp"

#include <charconv>
#include <cmath>
#include <fstream>

namespace hal::replay {

kit::Result<std::vector<TextLine>> read_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) return ReadError{path, 0, "cannot open file"};
  std::vector<TextLine> lines;
  std::string text;
  int n = 0;
  while (std::getline(in, text)) {
    ++n;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    lines.push_back({n, std::move(text)});
  }
  if (in.bad()) return ReadError{path, n, "read error"};
  return lines;
}

bool is_comment_or_blank(std::string_view line, std::string_view comment_chars) {
  const auto first = line.find_first_not_of(" \t");
  if (first == std::string_view::npos) return true;
  return comment_chars.find(line[first]) != std::string_view::npos;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  const std::size_t n = line.size();
  auto is_space = [](char c) { return c == ' ' || c == '\t'; };
  while (i < n && is_space(line[i])) ++i;
  while (i < n) {
    std::size_t j = i;
    while (j < n && line[j] != ',' && !is_space(line[j])) ++j;
    out.push_back(line.substr(i, j - i));
    while (j < n && is_space(line[j])) ++j;
    if (j < n && line[j] == ',') {
      ++j;
      while (j < n && is_space(line[j])) ++j;
      if (j == n) out.push_back(std::string_view{});  // trailing comma: an empty last field
    }
    i = j;
  }
  return out;
}

std::optional<double> parse_double(std::string_view f) {
  if (!f.empty() && f.front() == '+') f.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (ec != std::errc{} || ptr != f.data() + f.size() || f.empty() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> parse_int(std::string_view f) {
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (ec != std::errc{} || ptr != f.data() + f.size() || f.empty()) return std::nullopt;
  return v;
}

std::optional<TimeNs> parse_timestamp_ns(std::string_view f) {
  auto v = parse_int(f);
  if (!v || *v < 0) return std::nullopt;
  return *v;
}

std::optional<TimeNs> parse_timestamp_seconds(std::string_view f) {
  const auto dot = f.find('.');
  const std::string_view whole = f.substr(0, dot);
  std::string_view frac = dot == std::string_view::npos ? std::string_view{} : f.substr(dot + 1);
  auto s = parse_int(whole);
  if (!s || *s < 0 || *s > 9'000'000'000LL) return std::nullopt;
  std::int64_t ns = 0;
  std::int64_t scale = 100'000'000;
  for (const char c : frac) {
    if (c < '0' || c > '9') return std::nullopt;
    ns += (c - '0') * scale;  // digits past the ninth are dropped (scale reaches 0)
    scale /= 10;
  }
  return *s * kNsPerS + ns;
}

kit::Result<std::vector<double>> parse_numeric_row(const std::string& file, const TextLine& line,
                                              std::size_t first_field, std::size_t min_fields) {
  const auto fields = split_fields(line.text);
  if (fields.size() < min_fields) {
    return ReadError{file, line.number,
                     "expected at least " + std::to_string(min_fields) + " fields, found " +
                         std::to_string(fields.size())};
  }
  std::vector<double> out;
  out.reserve(fields.size() - first_field);
  for (std::size_t k = first_field; k < fields.size(); ++k) {
    auto v = parse_double(fields[k]);
    if (!v) {
      return ReadError{file, line.number,
                       "field " + std::to_string(k + 1) + " is not a finite number: '" + std::string(fields[k]) + "'"};
    }
    out.push_back(*v);
  }
  return out;
}

}  // namespace hal::replay
