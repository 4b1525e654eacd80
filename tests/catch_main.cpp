// The one Catch2 main shared by every test program.
//
// Catch2 v2 exits 0 when the test names it is given match no test case, so
// a ctest entry whose name was mangled on the way (catch_discover_tests cuts
// names at ';') would "pass" without running anything. This main refuses
// that: a filter that selects nothing is an error.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdio>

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
  return session.run();
}
