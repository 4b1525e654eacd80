#pragma once
// What the catalog's tests share: a scratch folder, records and images made
// from a number (so a test can say what it expects back), a forked child.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "payload/catalog/capture.hpp"

namespace catalog_test {

class ScratchFolder {
 public:
  ScratchFolder() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("mav_catalog_test_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
  }
  ~ScratchFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string str() const { return path_.string(); }
  std::filesystem::path path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A record whose every field follows from n.
inline payload::catalog::CaptureRecord make_record(int n, const char* mission = "hold_survey") {
  payload::catalog::CaptureRecord r;
  r.t = 1'000'000'000LL * n + 123;
  r.wall_ns = 1'800'000'000'000'000'000LL + n;
  r.position = Eigen::Vector3d(0.5 * n, 1.0 + 0.25 * n, 2.0 + 0.125 * n);
  r.roll = 0.01 * n;
  r.pitch = -0.02 * n;
  r.yaw = 0.1 * n;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) r.covariance(i, j) = i == j ? 0.001 * (n + i + 1) : 0.0001 * (i + j + n);
  }
  r.position_valid = n % 2 == 0;
  (void)r.sources.assign("laser,mirror_height,tracker");
  (void)r.camera.assign("down");
  r.exposure_ns = 5'000'000 + n;
  r.gain = n % 100;
  r.sequence = static_cast<std::uint32_t>(1000 + n);
  (void)r.mission.assign(mission);
  r.item = n % 7;
  return r;
}

inline std::vector<std::uint8_t> make_pixels(std::uint32_t width, std::uint32_t height, std::uint32_t seed) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(width) * height);
  std::mt19937 rng(seed);
  for (auto& p : px) p = static_cast<std::uint8_t>(rng());
  return px;
}

// Runs f in a child process; returns its wait status.
template <class F>
int in_child(F f) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    int code = 99;
    try {
      code = f();
    } catch (...) {
      code = 98;
    }
    ::_exit(code);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

}  // namespace catalog_test
