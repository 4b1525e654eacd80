#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "hal/replay/angle_repair.hpp"
#include "hal/replay/interpolation.hpp"

using namespace hal::replay;
using hal::kit::wrap_angle;
constexpr double kPi = std::numbers::pi;

namespace {
// Yaw turning at 0.3 rad/s through the wrap, sampled at 200 Hz.
void make_turn(std::vector<hal::TimeNs>& t, std::vector<double>& yaw, std::vector<double>& rate, int n) {
  for (int k = 0; k < n; ++k) {
    t.push_back(k * 5 * hal::kNsPerMs);
    yaw.push_back(wrap_angle(3.0 + 0.3 * k * 0.005));
    rate.push_back(0.3);
  }
}
}  // namespace

TEST_CASE("a clean wrap is not a defect") {
  std::vector<hal::TimeNs> t;
  std::vector<double> yaw, rate;
  make_turn(t, yaw, rate, 400);
  const auto before = yaw;
  const auto rep = repair_angle_series(t, yaw, &rate, AngleRepairOptions{});
  CHECK(rep.flagged == 0);
  CHECK(yaw == before);
}

TEST_CASE("a resampled wrap (ramp through 0, values beyond pi) is bridged along the integrated rate") {
  std::vector<hal::TimeNs> t;
  std::vector<double> yaw, rate;
  make_turn(t, yaw, rate, 400);
  const auto truth = yaw;
  // The sFly Vicon artefact: around the wrap the values ramp 3.69 -> 0 -> -3.69.
  const double ramp[] = {3.41, 3.69, 3.50, 2.56, 0.94, -0.94, -2.56, -3.50, -3.69, -3.41};
  std::size_t wrap_at = 0;
  while (yaw[wrap_at] > 0) ++wrap_at;
  for (std::size_t i = 0; i < 10; ++i) yaw[wrap_at - 5 + i] = ramp[i];
  AngleRepairOptions o;
  o.margin = 3;
  const auto rep = repair_angle_series(t, yaw, &rate, o);
  CHECK(rep.flagged >= 8);
  REQUIRE(rep.spans.size() == 1);
  for (std::size_t k = 0; k < yaw.size(); ++k) {
    INFO("sample " << k);
    CHECK(std::abs(wrap_angle(yaw[k] - truth[k])) < 1e-9);
    CHECK(std::abs(yaw[k]) <= kPi);
  }
}

TEST_CASE("without a rate the bridge is linear in the angle, the short way round") {
  std::vector<hal::TimeNs> t;
  std::vector<double> yaw, rate;
  make_turn(t, yaw, rate, 400);
  const auto truth = yaw;
  std::size_t wrap_at = 0;
  while (yaw[wrap_at] > 0) ++wrap_at;
  yaw[wrap_at] = 3.6;  // beyond pi
  yaw[wrap_at + 1] = 0.5;  // an impossible step
  const auto rep = repair_angle_series(t, yaw, nullptr, AngleRepairOptions{});
  CHECK(rep.flagged == 2);
  CHECK(rep.replaced == 2);
  // The true series is linear in time, so the linear bridge restores it.
  CHECK(std::abs(wrap_angle(yaw[wrap_at] - truth[wrap_at])) < 1e-9);
  CHECK(std::abs(wrap_angle(yaw[wrap_at + 1] - truth[wrap_at + 1])) < 1e-9);
}

TEST_CASE("one bad sample between good neighbours is replaced, as the sFly IMU yaw's") {
  std::vector<hal::TimeNs> t = {0, 5'000'000, 10'000'000, 15'000'000, 20'000'000};
  std::vector<double> yaw = {3.134, 3.137, 1.153, -3.140, -3.137};
  const auto rep = repair_angle_series(t, yaw, nullptr, AngleRepairOptions{});
  CHECK(rep.flagged == 1);
  // Mid-way between 3.137 and -3.140 the short way round.
  CHECK(wrap_angle(yaw[2] - 3.137) == Approx(0.5 * (2 * kPi - 6.277)).margin(1e-12));
  CHECK(yaw[1] == 3.137);
  CHECK(yaw[3] == -3.140);
}

TEST_CASE("an unwrapped series (continuous, beyond pi) is valid as recorded and left alone") {
  // A yaw turning 1 rad/s for 10 s from 0, never wrapped: it reaches 10 rad.
  std::vector<hal::TimeNs> t;
  std::vector<double> yaw;
  for (int k = 0; k < 2000; ++k) {
    t.push_back(k * 5 * hal::kNsPerMs);
    yaw.push_back(1.0 * k * 0.005);
  }
  const auto before = yaw;
  const auto rep = repair_angle_series(t, yaw, nullptr, AngleRepairOptions{});
  CHECK(rep.unwrapped);
  CHECK(rep.flagged == 0);
  CHECK(rep.replaced == 0);
  CHECK(yaw == before);
  // One sample that jumps in the same series is the only defect: it alone is
  // bridged, back onto the line, and nothing beyond pi is taken for one.
  yaw[1400] += 2.0;
  const auto bad = repair_angle_series(t, yaw, nullptr, AngleRepairOptions{});
  CHECK(bad.unwrapped);
  CHECK(bad.flagged == 1);
  CHECK(bad.replaced == 1);
  for (std::size_t k = 0; k < yaw.size(); ++k) {
    INFO("sample " << k);
    CHECK(std::abs(yaw[k] - before[k]) < 1e-9);
  }
}
