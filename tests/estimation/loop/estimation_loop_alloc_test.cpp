// The estimation loop's cycle touches no heap: drained samples, fusion,
// log encoding and publishing all run on storage made at construction; nor
// does the laser worker's, per scan (scan conversion, laser odometry, mirror
// heights, the output rings).
#include <catch2/catch.hpp>

#include "tests/estimation/loop/loop_rig.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace loop_test;

TEST_CASE("the estimation loop's cycle never allocates after start-up", "[loop][alloc]") {
  Options o;
  o.faults.push_back({Fault::camera_black, 3 * kSec, 4 * kSec});
  o.faults.push_back({Fault::tracker_outlier, 5 * kSec, 5 * kSec + 50 * kMs});
  // Both ways of predicting the published estimate (the forward copy of the
  // filter through the queued camera increments is a member, not a temporary).
  const bool through_camera = GENERATE(false, true);
  o.configure = [through_camera](ef::FusionConfig& c) { c.publish_through_camera = through_camera; };
  INFO("publish_through_camera " << through_camera);
  auto rig = std::make_unique<Rig>(config(o));
  rig->run_worker = false;
  std::size_t allocations = 0, cycles = 0, worker_allocations = 0, scans = 0;
  fly(*rig, o, 8 * kSec, [&](const hal::Tick& t) {
    test_support::AllocationCounter counter;
    rig->loop.step(t);
    const std::size_t loop_count = counter.count();
    test_support::AllocationCounter worker_counter;
    const int processed = rig->laser_worker.process_ready();
    if (t.now > 1 * kSec) {  // after the first scans have set the laser's keyframe
      allocations += loop_count;
      worker_allocations += worker_counter.count();
      scans += static_cast<std::size_t>(processed);
      ++cycles;
    }
  });
  CHECK(cycles > 600);
  CHECK(allocations == 0);
  CHECK(scans > 60);  // 10 Hz for 7 s
  CHECK(worker_allocations == 0);
  CHECK(rig->laser_worker.counters().valid > 60);
  CHECK(rig->loop.core().estimate().position_valid);
}
