#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "estimation/loop/log_writer.hpp"

using estimation::loop::LogBlock;
using estimation::loop::LogWriter;

namespace {
std::filesystem::path temp_path(const std::string& name) {
  std::random_device rd;
  return std::filesystem::temp_directory_path() / (std::to_string(rd()) + name);
}
}  // namespace

TEST_CASE("the log writer refuses a path it cannot open with an error naming the file", "[loop][log]") {
  const std::string path = (temp_path("no-such-dir") / "estimator.log").string();
  LogWriter w(path);
  CHECK_FALSE(w.ok());
  REQUIRE_FALSE(w.status().ok());
  CHECK(w.status().error().code() == hal::kit::Errc::not_found);
  CHECK(w.status().error().where() == path);
  CHECK(w.status().error().view().find("No such file") != std::string_view::npos);
}

TEST_CASE("the log writer writes the header and the ring's blocks to its file", "[loop][log]") {
  const std::filesystem::path path = temp_path("estimator.log");
  {
    LogWriter w(path.string(), 4);
    REQUIRE(w.ok());
    CHECK(w.status().ok());
    w.start();
    LogBlock block;
    block.size = 3;
    block.bytes[0] = 7;
    block.bytes[1] = 8;
    block.bytes[2] = 9;
    REQUIRE(w.ring().try_push(block));
    w.stop();
    CHECK(w.bytes_written() == 3);
    CHECK(w.write_errors() == 0);
  }
  std::string bytes(64, '\0');
  std::FILE* f = std::fopen(path.string().c_str(), "rb");
  REQUIRE(f != nullptr);
  bytes.resize(std::fread(bytes.data(), 1, bytes.size(), f));
  std::fclose(f);
  std::filesystem::remove(path);
  REQUIRE(bytes.size() == sizeof estimation::loop::kLogMagic + 3);
  CHECK(bytes.compare(0, 8, std::string(estimation::loop::kLogMagic, 8)) == 0);
  CHECK(bytes.substr(8) == std::string("\x07\x08\x09"));
}
