#include "hal/replay/stream_reader.hpp"

namespace hal::replay {

kit::Result<std::size_t> read_table(const std::string& path, const TableSpec& spec,
                               const std::function<std::string(TimeNs, const std::vector<double>&)>& row) {
  auto lines = read_lines(path);
  if (!lines) return lines.error();
  std::size_t count = 0;
  TimeNs last = -1;
  for (const TextLine& line : lines.value()) {
    if (is_comment_or_blank(line.text, spec.comment_chars)) continue;
    const auto fields = split_fields(line.text);
    if (fields.empty()) continue;
    const auto t = spec.unit == TimestampUnit::nanoseconds ? parse_timestamp_ns(fields[0])
                                                            : parse_timestamp_seconds(fields[0]);
    if (!t) return ReadError{path, line.number, "bad timestamp '" + std::string(fields[0]) + "'"};
    if (*t <= last) return ReadError{path, line.number, "timestamp does not increase"};
    last = *t;
    auto values = parse_numeric_row(path, line, 1, spec.min_values + 1);
    if (!values) return values.error();
    const std::string reason = row(*t, values.value());
    if (!reason.empty()) return ReadError{path, line.number, reason};
    ++count;
  }
  if (count == 0) return ReadError{path, 0, "no data lines"};
  return count;
}

}  // namespace hal::replay
