#pragma once
// Readers return hal::kit::Result<T>; their errors name the file and the line
// (1-based; 0 when the error is about the file as a whole). ReadError makes
// such an error (code invalid_data: what was read is wrong). Readers never
// throw on bad input.
#include <string_view>

#include "hal/kit/result.hpp"

namespace hal::replay {

struct ReadError : kit::Error {
  ReadError(std::string_view file, int line, std::string_view reason) noexcept
      : kit::Error(kit::Errc::invalid_data, file, line, reason) {}
};

}  // namespace hal::replay
