#pragma once
// A test case that cannot run here (its data set is not on this machine) is
// reported by ctest as skipped, never as passed: MAV_SKIP("why") records the
// reason, prints it, and leaves the test case. The shared main
// (tests/catch_main.cpp) then exits with kSkipExitCode, unless something
// failed, and mav_test gives every ctest SKIP_RETURN_CODE kSkipExitCode.
// On the host each test case is its own ctest; on the Atom a ctest is a whole
// program, which is then reported skipped if any of its cases was.
#include <string>

#include <catch2/catch.hpp>

namespace test_support {

inline constexpr int kSkipExitCode = 4;  // toolchain/project.cmake: mav_test's SKIP_RETURN_CODE

// Records that the running test case was skipped (defined in tests/catch_main.cpp).
void mark_skipped(const std::string& reason);
// Whether any test case of this run was skipped.
bool any_skipped() noexcept;

}  // namespace test_support

#define MAV_SKIP(reason)                            \
  do {                                              \
    const std::string mav_skip_reason_ = (reason);  \
    WARN("skipped: " << mav_skip_reason_);          \
    ::test_support::mark_skipped(mav_skip_reason_); \
    return;                                         \
  } while (false)
