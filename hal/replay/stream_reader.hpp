#pragma once
// Reads one time-stamped numeric table (a CSV of the EuRoC folder or a text
// log of sFly) into samples, with file:line errors for every defect: a
// non-numeric field, too few fields, a timestamp that does not increase.
#include <functional>
#include <string>
#include <vector>

#include "hal/replay/text_table.hpp"

namespace hal::replay {

enum class TimestampUnit { nanoseconds, seconds };

struct TableSpec {
  std::string comment_chars = "#";
  TimestampUnit unit = TimestampUnit::nanoseconds;
  std::size_t min_values = 1;  // numeric fields after the timestamp
};

// Calls row(t, values) for each data line, in order. `row` may reject a line
// by returning a reason (non-empty string).
kit::Result<std::size_t> read_table(const std::string& path, const TableSpec& spec,
                               const std::function<std::string(TimeNs, const std::vector<double>&)>& row);

}  // namespace hal::replay
