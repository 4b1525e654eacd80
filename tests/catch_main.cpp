// The one Catch2 main shared by every test program.
//
// Catch2 v2 exits 0 when the test names it is given match no test case, so
// a ctest entry whose name was mangled on the way (catch_discover_tests cuts
// names at ';') would "pass" without running anything. This main refuses
// that: a filter that selects nothing is an error.
//
// A test case that cannot run here calls MAV_SKIP (tests/support/skip.hpp);
// the program then exits with test_support::kSkipExitCode, which ctest
// reports as skipped, unless something failed. A failing run never returns
// that code (4 failures would otherwise read as a skip).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include "support/skip.hpp"  // beside this file: mav_catch_main has no include path of ours

namespace test_support {
namespace {
bool g_skipped = false;
}  // namespace

void mark_skipped(const std::string& reason) {
  g_skipped = true;
  std::fprintf(stderr, "SKIPPED: %s\n", reason.c_str());
}

bool any_skipped() noexcept { return g_skipped; }

}  // namespace test_support

int main(int argc, char* argv[]) {
  Catch::Session session;
  if (const int rc = session.applyCommandLine(argc, argv); rc != 0) return rc;
  const Catch::Config& config = session.config();
  const bool listing = config.listTests() || config.listTestNamesOnly() || config.listTags() || config.listReporters();
  if (!listing && config.testSpec().hasFilters() &&
      Catch::filterTests(Catch::getAllTestCasesSorted(config), config.testSpec(), config).empty()) {
    std::fprintf(stderr, "%s: the test names or tags given match no test case (a ';' in a test name?)\n", argv[0]);
    return 2;
  }
  const int failed = session.run();
  if (failed != 0) return failed == test_support::kSkipExitCode ? failed + 1 : failed;
  return test_support::any_skipped() ? test_support::kSkipExitCode : 0;
}
