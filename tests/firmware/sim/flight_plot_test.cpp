#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "firmware/sim/flight_plot.hpp"

namespace {

// A 20 s flight at 1 m, its estimate `error` metres off in x from t = 10 s.
firmware::sim::PlotInput flight_with_error(double error) {
  firmware::sim::PlotInput in;
  in.title = "test";
  for (int k = 0; k <= 200; ++k) {
    firmware::sim::PlotSample s;
    s.t = 0.1 * k;
    s.truth = Eigen::Vector3d(5, 5, 1);
    s.estimate = s.truth + Eigen::Vector3d(s.t >= 10.0 ? error : 0.01, 0, 0);
    s.reference = s.truth;
    s.phase = control::FlightPhase::at_waypoint;
    s.position_valid = true;
    in.samples.push_back(s);
  }
  return in;
}

// Pixels of the clip mark's colour (BGR 200, 0, 200) in the image.
int clip_marks(const firmware::sim::PlotInput& in) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("flight_plot_test_" + std::to_string(::getpid()) + ".png")).string();
  REQUIRE(firmware::sim::write_flight_plot(path, control::Mission{}, in));
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  std::filesystem::remove(path);
  REQUIRE(!img.empty());
  int n = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, c);
      n += (p[0] == 200 && p[1] == 0 && p[2] == 200) ? 1 : 0;
    }
  }
  return n;
}

}  // namespace

TEST_CASE("the error panel marks where it clips an error beyond its 2 m scale, and only then") {
  CHECK(clip_marks(flight_with_error(5.0)) > 100);  // 100 samples cut: a tick above each
  CHECK(clip_marks(flight_with_error(1.5)) == 0);   // within the scale: nothing cut, no mark
}
