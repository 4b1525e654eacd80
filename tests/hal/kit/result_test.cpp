#include "hal/kit/result.hpp"

#include <cerrno>
#include <cstring>

#include <string>
#include <type_traits>

#include <catch2/catch.hpp>

using namespace hal::kit;

namespace {
Result<int> parse_positive(int x) noexcept {
  if (x <= 0) return Error{Errc::invalid_argument, "not positive: " + std::to_string(x)};
  return x;
}
Status arm(bool ready) noexcept {
  if (!ready) return Error{Errc::failed_precondition, "preflight: battery-low"};
  return {};
}
}  // namespace

namespace demo_codec {
enum class FrameError : unsigned char { none = 0, bad_crc, count };
const char* to_string(FrameError e) noexcept { return e == FrameError::bad_crc ? "bad crc" : "none"; }
}  // namespace demo_codec

TEST_CASE("a Result holds a value or an error with a code and a message") {
  const auto good = parse_positive(3);
  REQUIRE(good.ok());
  CHECK(good.value() == 3);
  CHECK(*good == 3);
  const auto bad = parse_positive(-2);
  REQUIRE_FALSE(bad);
  CHECK(bad.error().code() == Errc::invalid_argument);
  CHECK(bad.error().view() == "not positive: -2");
  CHECK(bad.error().where().empty());
  CHECK(bad.value_or(7) == 7);
  CHECK(std::string(to_string(bad.error().code())) == "invalid argument");
}

TEST_CASE("a Status is success by default or an error") {
  CHECK(arm(true).ok());
  const Status s = arm(false);
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code() == Errc::failed_precondition);
  CHECK(s.error().message() == "preflight: battery-low");
}

TEST_CASE("an error about a place formats as where then line then reason and keeps the parts") {
  const Error e{Errc::invalid_data, "mav0/imu0/data.csv", 12, "bad timestamp 'x'"};
  CHECK(e.view() == "mav0/imu0/data.csv:12: bad timestamp 'x'");
  CHECK(std::string(e.c_str()) == e.message());
  CHECK(e.where() == "mav0/imu0/data.csv");
  CHECK(e.line() == 12);
  CHECK(e.reason() == "bad timestamp 'x'");
  const Error whole{Errc::not_found, "cam0/sensor.yaml", 0, "cannot open file"};
  CHECK(whole.view() == "cam0/sensor.yaml: cannot open file");
  CHECK(whole.line() == 0);
}

TEST_CASE("an overlong error keeps the whole reason and the end of the place cut with dots") {
  const std::string path = "/" + std::string(300, 'd') + "/state_groundtruth_estimate0/data.csv";
  const Error e{Errc::invalid_data, path, 7, "timestamp does not increase"};
  CHECK(e.view().size() == Error::kCapacity);
  CHECK(e.reason() == "timestamp does not increase");
  CHECK(e.where().substr(0, 3) == "...");
  CHECK(e.where().ends_with("estimate0/data.csv"));
  const Error long_reason{Errc::internal, std::string(400, 'r')};
  CHECK(long_reason.view().size() == Error::kCapacity);
  CHECK(long_reason.view().ends_with("r..."));
}

TEST_CASE("making and copying and reading results throws nothing") {
  static_assert(std::is_nothrow_copy_constructible_v<Error>);
  static_assert(std::is_nothrow_copy_constructible_v<Result<double>>);
  static_assert(std::is_nothrow_move_constructible_v<Status>);
  static_assert(noexcept(Error{Errc::io, "x"}));
  static_assert(noexcept(std::declval<const Result<int>&>().value()));
  static_assert(noexcept(std::declval<const Status&>().error()));
  Result<std::string> r = std::string("moved in");
  const std::string s = std::move(r).value();
  CHECK(s == "moved in");
}

TEST_CASE("a codec error kind becomes invalid data about the codec with the kind as its reason") {
  static_assert(noexcept(codec_error(demo_codec::FrameError::bad_crc, "demo")));
  const Error e = codec_error(demo_codec::FrameError::bad_crc, "demo");
  CHECK(e.code() == Errc::invalid_data);
  CHECK(e.where() == "demo");
  CHECK(e.reason() == "bad crc");
  CHECK(e.view() == "demo: bad crc");
  const Result<int> r = codec_error(demo_codec::FrameError::bad_crc, "demo");
  CHECK(error_text(r) == "demo: bad crc");
}

TEST_CASE("a failed system call's error names the device then the call then the errno text") {
  const Error e = system_call_error(Errc::unavailable, "can0", "bind", ENODEV);
  CHECK(e.code() == Errc::unavailable);
  CHECK(e.where() == "can0");
  CHECK(e.reason() == std::string("bind: ") + std::strerror(ENODEV));
  CHECK(e.view() == std::string("can0: bind: ") + std::strerror(ENODEV));
}
