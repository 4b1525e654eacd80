#include <catch2/catch.hpp>

#include "hal/replay/text_table.hpp"

using namespace hal::replay;

TEST_CASE("decimal-second timestamps convert to nanoseconds exactly at Unix epochs") {
  // Through a double this would come out as ...201941044 or similar.
  CHECK(parse_timestamp_seconds("1230816731.201941") == 1230816731201941000LL);
  CHECK(parse_timestamp_seconds("12.5") == 12500000000LL);
  CHECK(parse_timestamp_seconds("7") == 7000000000LL);
  CHECK(parse_timestamp_seconds("1.0000000019") == 1000000001LL);  // digits past ns dropped
  CHECK_FALSE(parse_timestamp_seconds("1.2e3").has_value());
  CHECK_FALSE(parse_timestamp_seconds("-1.5").has_value());
  CHECK_FALSE(parse_timestamp_seconds("").has_value());
}

TEST_CASE("nanosecond timestamps reject signs, fractions and garbage") {
  CHECK(parse_timestamp_ns("1403636579763555584") == 1403636579763555584LL);
  CHECK_FALSE(parse_timestamp_ns("-5").has_value());
  CHECK_FALSE(parse_timestamp_ns("12.5").has_value());
  CHECK_FALSE(parse_timestamp_ns("12a").has_value());
}

TEST_CASE("fields split on commas and white space, keeping empty fields between commas") {
  const auto f = split_fields("1, 2.5,,  x\t7,");
  REQUIRE(f.size() == 6);
  CHECK(f[0] == "1");
  CHECK(f[1] == "2.5");
  CHECK(f[2].empty());
  CHECK(f[3] == "x");
  CHECK(f[4] == "7");
  CHECK(f[5].empty());
  CHECK(split_fields("  a  b ").size() == 2);
}

TEST_CASE("numbers must be finite and whole fields") {
  CHECK(parse_double("-0.25") == -0.25);
  CHECK(parse_double("+3") == 3.0);
  CHECK_FALSE(parse_double("nan").has_value());
  CHECK_FALSE(parse_double("inf").has_value());
  CHECK_FALSE(parse_double("1.5x").has_value());
  CHECK_FALSE(parse_double("").has_value());
}

TEST_CASE("a numeric row names the field that is not a number") {
  const auto r = parse_numeric_row("f.csv", TextLine{12, "1,2,zz,4"}, 1, 2);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().where() == "f.csv");
  CHECK(r.error().line() == 12);
  CHECK(r.error().reason().find("field 3") != std::string::npos);
  CHECK(r.error().message().rfind("f.csv:12: ", 0) == 0);
}
