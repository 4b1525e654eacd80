#pragma once
// Line-oriented reading of the text tables both dataset formats use, with the
// line number kept for error messages.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hal/replay/result.hpp"
#include "hal/time.hpp"

namespace hal::replay {

struct TextLine {
  int number = 0;  // 1-based
  std::string text;
};

// Every line of a file; an error when it cannot be opened.
kit::Result<std::vector<TextLine>> read_lines(const std::string& path);

// True for a line that holds no data: empty, blank, or starting with one of
// the comment characters.
bool is_comment_or_blank(std::string_view line, std::string_view comment_chars);

// Splits on commas and/or white space; empty fields between two commas count.
std::vector<std::string_view> split_fields(std::string_view line);

std::optional<double> parse_double(std::string_view field);
std::optional<std::int64_t> parse_int(std::string_view field);

// A timestamp in integer nanoseconds ("1403636579763555584").
std::optional<TimeNs> parse_timestamp_ns(std::string_view field);
// A timestamp in decimal seconds ("1230816731.201941"), converted exactly
// (no trip through double, which would lose microseconds at Unix epochs).
std::optional<TimeNs> parse_timestamp_seconds(std::string_view field);

// Parses every field of a data line as a double. On failure names the field.
kit::Result<std::vector<double>> parse_numeric_row(const std::string& file, const TextLine& line,
                                              std::size_t first_field, std::size_t min_fields);

}  // namespace hal::replay
