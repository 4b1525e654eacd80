// Test cases for check_skip_exit_codes.cmake, which runs this program with
// one filter at a time and checks its exit status (it is not a ctest itself:
// two of its cases fail on purpose).
#include <catch2/catch.hpp>

#include "tests/support/skip.hpp"

TEST_CASE("probe: passes", "[passes]") { CHECK(1 + 1 == 2); }

TEST_CASE("probe: its data is missing", "[skips]") {
  MAV_SKIP("no data here");
  FAIL("MAV_SKIP returned into the test case");
}

TEST_CASE("probe: fails 1", "[fails]") { CHECK(1 + 1 == 3); }
TEST_CASE("probe: fails 2", "[four_fail]") { CHECK(false); }
TEST_CASE("probe: fails 3", "[four_fail]") { CHECK(false); }
TEST_CASE("probe: fails 4", "[four_fail]") { CHECK(false); }
TEST_CASE("probe: fails 5", "[four_fail]") { CHECK(false); }
