// Proof that a frame of the fast floor renderer touches no heap once it is
// built: a program of its own, since the allocation counter is global.
#include <catch2/catch.hpp>
#include <vector>

#include "firmware/sim/sim_description.hpp"
#include "hal/sim/camera/fast_floor_renderer.hpp"
#include "hal/sim/camera/sequence.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace hal::sim::camera;

TEST_CASE("rendering a frame with every sensor effect allocates nothing") {
  auto tex = std::make_shared<FloorTexture>(make_synthetic_texture(256, 3), 0.0025);
  FastFloorRenderer fast(scaled_camera(firmware::builtin_vehicle().camera.calibration, 1.0), tex);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(fast.camera().width * fast.camera().height));
  SensorEffects fx;
  fx.gain = 1.1;
  fx.vignetting = 0.25;
  fx.noise_sigma = 2.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // looking down
  test_support::AllocationCounter allocations;
  for (int k = 0; k < 5; ++k) {
    T.translation() = Eigen::Vector3d(0.1 * k, -0.05 * k, 1.0 + 0.3 * k);
    fx.noise_seed = static_cast<std::uint64_t>(k);
    REQUIRE(fast.render(T, fx, {buf.data(), buf.size()}, static_cast<std::size_t>(fast.camera().width)));
  }
  CHECK(allocations.count() == 0);
  CHECK(fast.stats().frames == 5);
  // The counter sees a frame's worth of scratch if one is made (the proof can fail).
  allocations.restart();
  std::vector<float> scratch(static_cast<std::size_t>(fast.camera().width));
  CHECK(allocations.count() == 1);
  CHECK(scratch.size() == 752);
}
