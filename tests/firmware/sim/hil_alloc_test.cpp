// The flight image's loop bodies allocate nothing in flight: a whole
// hardware-in-the-loop flight with the camera, each lockstep step of the
// topology (drivers, camera and odometer, laser worker, estimation loop,
// control loop) counted on its own once the vehicle is airborne. The world
// and the test's recorder are not flight code and are not counted.
//
// The capture path is on (a catalog, a capture at the first waypoint): the
// control loop's request, the estimation loop's poses and the camera
// thread's copy into the capture worker's slot are counted with the rest;
// the worker's own thread writes the file and the row meanwhile.
//
// The one exception, measured here and bounded so that it cannot grow
// unseen: the ground-camera odometer on the camera thread (not a real-time
// loop) allocates inside OpenCV's feature detection and tracking, about 180
// times a frame (docs/benchmarks.md). The drivers' step alone is proven
// allocation-free in tests/drivers/ueye/ueye_alloc_test.cpp.
#include <catch2/catch.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <unistd.h>

#include "firmware/sim/hil_flight.hpp"
#include "tests/support/allocation_counter.hpp"

namespace {

class CountPerTask final : public hal::LockstepSchedule::Observer {
 public:
  explicit CountPerTask(hal::TimeNs from) : from_(from) {}
  void before(std::size_t, const hal::Tick& t) override {
    counting_ = t.now >= from_;
    if (counting_) start_ = test_support::allocations_since_start();
  }
  void after(std::size_t task, const hal::Tick&) override {
    if (!counting_) return;
    const std::size_t n = test_support::allocations_since_start() - start_;
    if (task >= allocations.size()) {
      allocations.resize(task + 1, 0);  // outside the counted window: after the step
      steps.resize(task + 1, 0);
    }
    allocations[task] += n;
    ++steps[task];
  }
  std::vector<std::size_t> allocations, steps;

 private:
  hal::TimeNs from_;
  bool counting_ = false;
  std::size_t start_ = 0;
};

}  // namespace

TEST_CASE("hil: in flight, no step of the image's topology allocates (drivers, camera, laser, estimation, control)") {
  control::Mission m;
  m.takeoff_height = 1.5;
  m.speed = 0.8;
  m.waypoints = {{4.0, 2.5, 1.5, 0.0, 1.0, true}, {3.0, 3.5, 1.8, 1.0, 1.0, false}};
  firmware::sim::HilConfig cfg;
  cfg.seed = 2;
  cfg.camera = true;
  // The start request comes at 3 s; from 8 s the vehicle is climbing or flying.
  CountPerTask count(8 * hal::kNsPerS);
  cfg.observer = &count;
  const std::filesystem::path catalog =
      std::filesystem::temp_directory_path() / ("mav_hil_alloc_catalog_" + std::to_string(::getpid()));
  cfg.catalog_dir = catalog.string();
  const firmware::sim::HilResult r = firmware::sim::fly_hil(m, cfg);
  std::filesystem::remove_all(catalog);
  REQUIRE(r.start_error.empty());
  CHECK(r.capture.worker.stored == 1);  // the capture went through while counted
  REQUIRE(r.reached_end);  // it flew the whole mission while counted
  // Task indices in fly_hil's order: world, then the topology's (asctec, urg, camera, laser,
  // estimation, control; firmware/topology.hpp), then the operator/recorder.
  const char* const names[] = {"world", "asctec", "urg", "camera", "laser", "estimation", "control"};
  REQUIRE(count.allocations.size() >= 7);
  for (std::size_t i = 1; i < 7; ++i) {
    INFO(names[i] << ": " << count.allocations[i] << " allocations in " << count.steps[i] << " steps");
    CHECK(count.steps[i] > 1000);
    if (i != 3) CHECK(count.allocations[i] == 0);
  }
  // The camera step: the odometer's allocations per frame it processed while counted.
  REQUIRE(r.frames_processed > 200);
  const double counted_frames = static_cast<double>(r.frames_processed) - 5.0 * 20.0;  // ~5 s before counting
  const double per_frame = static_cast<double>(count.allocations[3]) / counted_frames;
  INFO("camera: " << per_frame << " allocations per frame");
  CHECK(per_frame < 400);
}
