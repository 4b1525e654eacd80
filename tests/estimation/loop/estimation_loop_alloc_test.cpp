// The estimation loop's cycle touches no heap: drained samples, fusion,
// laser odometry, log encoding and publishing all run on storage made at
// construction.
#include <catch2/catch.hpp>

#include "tests/estimation/loop/loop_rig.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace loop_test;

TEST_CASE("the estimation loop's cycle never allocates after start-up", "[loop][alloc]") {
  Options o;
  o.faults.push_back({Fault::camera_black, 3 * kSec, 4 * kSec});
  o.faults.push_back({Fault::tracker_outlier, 5 * kSec, 5 * kSec + 50 * kMs});
  auto rig = std::make_unique<Rig>(config(o));
  std::size_t allocations = 0, cycles = 0;
  fly(*rig, o, 8 * kSec, [&](const hal::Tick& t) {
    test_support::AllocationCounter counter;
    rig->loop.step(t);
    if (t.now > 1 * kSec) {  // after the first scans have set the laser's keyframe
      allocations += counter.count();
      ++cycles;
    }
  });
  CHECK(cycles > 600);
  CHECK(allocations == 0);
  CHECK(rig->loop.core().estimate().position_valid);
}
