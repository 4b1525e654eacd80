#pragma once
// A device call's outcome as one word for a test's CHECK: "ok" for success
// (a frame, for a receive or a dequeue), "nothing" for a receive or a dequeue
// that found nothing within its timeout, else the error code's text
// (hal::kit::to_string: "unavailable", "not found", "invalid argument", ...).
#include <string>

#include "hal/kit/result.hpp"

namespace test_support {

inline std::string outcome(const hal::kit::Status& s) { return s ? "ok" : hal::kit::to_string(s.error().code()); }
inline std::string outcome(const hal::kit::Result<bool>& r) {
  if (!r) return hal::kit::to_string(r.error().code());
  return *r ? "ok" : "nothing";
}

}  // namespace test_support
