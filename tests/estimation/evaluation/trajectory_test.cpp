#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "estimation/evaluation/trajectory.hpp"

using namespace estimation::evaluation;

namespace {
std::string temp_file(const std::string& name) {
  std::random_device rd;
  return (std::filesystem::temp_directory_path() / (std::to_string(rd()) + name)).string();
}
}  // namespace

TEST_CASE("a TUM trajectory round-trips with nanosecond timestamps") {
  Trajectory t;
  t.push_back(pose_from_xyz_rpy(1230816731201941000LL, -1.3, -3.4, 1.66, 0.01, -0.02, 3.1));
  t.push_back(pose_from_xyz_rpy(1230816731251941001LL, -1.2, -3.5, 1.65, 0.0, 0.0, -3.1));
  const std::string f = temp_file("rt.tum");
  REQUIRE(write_tum(f, t).ok());
  const auto r = read_tum(f);
  std::filesystem::remove(f);
  REQUIRE(r.ok());
  REQUIRE(r->size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK((*r)[i].t == t[i].t);
    CHECK(((*r)[i].p - t[i].p).norm() < 1e-9);
    CHECK((*r)[i].q.angularDistance(t[i].q) < 1e-8);
  }
  CHECK(yaw_of((*r)[1].q) == Approx(-3.1));
}

TEST_CASE("the TUM line order is timestamp tx ty tz qx qy qz qw") {
  const std::string f = temp_file("order.tum");
  std::ofstream(f) << "# comment\n12.5 1 2 3 0 0 0.7071067811865476 0.7071067811865476\n";
  const auto r = read_tum(f);
  std::filesystem::remove(f);
  REQUIRE(r.ok());
  REQUIRE(r->size() == 1);
  CHECK((*r)[0].t == 12'500'000'000LL);
  CHECK((*r)[0].p.y() == 2.0);
  CHECK(yaw_of((*r)[0].q) == Approx(3.14159265358979 / 2));
}

TEST_CASE("a malformed TUM file is refused with its line") {
  const std::string f = temp_file("bad.tum");
  SECTION("too few numbers") {
    std::ofstream(f) << "# c\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n";
    const auto r = read_tum(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 3);
    CHECK(r.error().code() == hal::kit::Errc::invalid_data);
    CHECK(r.error().view().find(":3:") != std::string_view::npos);
  }
  SECTION("a non-unit quaternion") {
    std::ofstream(f) << "1.0 0 0 0 0 0 0 2\n";
    const auto r = read_tum(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 1);
  }
  SECTION("time going backwards") {
    std::ofstream(f) << "2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n";
    const auto r = read_tum(f);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().line() == 2);
  }
  std::filesystem::remove(f);
  const auto missing = read_tum(f);
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().code() == hal::kit::Errc::not_found);
  CHECK(missing.error().line() == 0);
  CHECK(missing.error().where() == f);
}

TEST_CASE("a TUM file that cannot be written is an i/o error naming the file") {
  const std::string f = (std::filesystem::temp_directory_path() / "no-such-dir-for-tum" / "out.tum").string();
  const hal::kit::Status s = write_tum(f, Trajectory{});
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().code() == hal::kit::Errc::io);
  CHECK(s.error().where() == f);
  CHECK(s.error().reason() == "cannot open for writing");
}
