#include <catch2/catch.hpp>

#include "hal/kit/number_text.hpp"

using hal::kit::parse_count;
using hal::kit::parse_double;

TEST_CASE("a number from text is the whole text, finite, or nothing") {
  CHECK(parse_double("2.5") == 2.5);
  CHECK(parse_double("-1e-3") == -1e-3);
  CHECK_FALSE(parse_double("abc"));
  CHECK_FALSE(parse_double("12abc"));
  CHECK_FALSE(parse_double(""));
  CHECK_FALSE(parse_double(" 3"));
  CHECK_FALSE(parse_double("nan"));
  CHECK_FALSE(parse_double("inf"));
  CHECK_FALSE(parse_double("1e999"));
}

TEST_CASE("a count is a non-negative integer without sign or fraction") {
  CHECK(parse_count("0") == 0u);
  CHECK(parse_count("641") == 641u);
  CHECK_FALSE(parse_count("-5"));
  CHECK_FALSE(parse_count("+5"));
  CHECK_FALSE(parse_count("2.5"));
  CHECK_FALSE(parse_count("abc"));
  CHECK_FALSE(parse_count(""));
  CHECK_FALSE(parse_count("99999999999999999999999"));
}
