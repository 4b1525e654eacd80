// fusion_replay --plates: the fused height's move over each crossing of a
// plate's box, measured against the error the second before the crossing.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "firmware/tools/fusion_replay_run.hpp"

namespace ft = firmware::tools;
namespace ev = estimation::evaluation;

namespace {

// A flight along x at 1 m/s, 100 Hz, 10 s; the estimate's z error is
// error(t) [m] on top of a truth at 1 m.
template <class F>
void flight(ev::Trajectory& estimate, ev::Trajectory& truth, F error) {
  for (int i = 0; i <= 1000; ++i) {
    const double t = 0.01 * i;
    ev::StampedPose p;
    p.t = static_cast<hal::TimeNs>(i) * 10'000'000;
    p.p = Eigen::Vector3d(t, 0.0, 1.0);
    truth.push_back(p);
    p.p.z() += error(t);
    estimate.push_back(p);
  }
}

}  // namespace

TEST_CASE("a dip over a plate is measured against the error before it, once per crossing", "[fusion_replay]") {
  ev::Trajectory estimate, truth;
  // A 2 cm offset throughout, a 5 cm dip while over x in [4, 5] m, and a
  // 1 cm bump at x = 8 m (no plate there: off the plates).
  flight(estimate, truth, [](double t) {
    double e = 0.02;
    if (t >= 4.0 && t <= 5.0) e -= 0.05;
    if (t >= 8.0 && t <= 8.2) e += 0.01;
    return e;
  });
  const std::vector<ft::PlateBox> plates{{{4.1, -0.3}, {4.9, 0.3}}, {{20.0, 0.0}, {21.0, 1.0}}};
  const ft::PlateMeasure m = ft::measure_plates(estimate, truth, plates);
  REQUIRE(m.crossings.size() == 1);
  CHECK(m.crossings[0].plate == 0);
  CHECK(m.crossings[0].t_in == Approx(4.0).margin(0.011));  // within 10 cm of the box
  CHECK(m.crossings[0].t_out == Approx(5.0).margin(0.011));
  CHECK(m.largest_move_m == Approx(0.05).margin(1e-9));     // the dip, not the 2 cm offset
  CHECK(m.max_error_over_m == Approx(0.03).margin(1e-9));
  CHECK(m.off_p50_m == Approx(0.02).margin(1e-9));
  CHECK(m.off_max_m == Approx(0.03).margin(1e-9));          // the bump, off the plates
  CHECK(ft::plates_text(m).find("largest move of the height error 5.0 cm") != std::string::npos);
}

TEST_CASE("a move within half a second after leaving a plate counts for that crossing", "[fusion_replay]") {
  ev::Trajectory estimate, truth;
  flight(estimate, truth, [](double t) { return t > 5.3 && t < 5.4 ? 0.04 : 0.0; });
  const ft::PlateMeasure late = ft::measure_plates(estimate, truth, {{{4.1, -0.3}, {4.9, 0.3}}});
  REQUIRE(late.crossings.size() == 1);
  CHECK(late.largest_move_m == Approx(0.04).margin(1e-9));
  ev::Trajectory estimate2, truth2;
  flight(estimate2, truth2, [](double t) { return t > 5.6 && t < 5.7 ? 0.04 : 0.0; });
  CHECK(ft::measure_plates(estimate2, truth2, {{{4.1, -0.3}, {4.9, 0.3}}}).largest_move_m == Approx(0.0).margin(1e-12));
}

TEST_CASE("the plates are read from a rendered dataset's description, and a missing list is an error",
          "[fusion_replay]") {
  const auto dir = std::filesystem::temp_directory_path() / "fusion_replay_plates_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "render.json");
    f << R"({"sensor_streams": {"hold": {"plates_under_path": [{"lo": [1, 2, 0], "hi": [1.5, 2.5, 0.1]}]}}})";
  }
  const auto plates = ft::read_plates(dir.string());
  REQUIRE(plates);
  REQUIRE(plates.value().size() == 1);
  CHECK(plates.value()[0].lo.x() == 1.0);
  CHECK(plates.value()[0].hi.y() == 2.5);
  {
    std::ofstream f(dir / "render.json");
    f << R"({"sensor_streams": {}})";
  }
  const auto none = ft::read_plates(dir.string());
  REQUIRE_FALSE(none);
  CHECK(none.error().message().find("plates_under_path") != std::string::npos);
  std::filesystem::remove_all(dir);
  CHECK_FALSE(ft::read_plates(dir.string()));
}
