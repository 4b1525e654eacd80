#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "estimation/vo/motion_filter.hpp"

using namespace estimation::vo;

TEST_CASE("The first increment initialises the velocity to increment over dt") {
  ConstantAccelerationFilter f;
  f.update(0.05, {0.01, -0.02, 0.005}, {1e-6, 1e-6, 1e-6});
  CHECK(f.velocity().x() == Approx(0.2));
  CHECK(f.velocity().y() == Approx(-0.4));
  CHECK(f.velocity().z() == Approx(0.1));
}

TEST_CASE("Under constant acceleration the filter converges to the true velocity and acceleration") {
  // v(t) = v0 + a t; the increment over [t - dt, t] is v(t) dt - a dt^2 / 2,
  // the paper's H = [dt 0] reads it as dt v, so the estimate lags by dt/2 * a.
  ConstantAccelerationFilter f({1.0, 1.0});
  const double dt = 0.05, v0 = 0.1, a = 0.4;
  double t = 0.0;
  for (int k = 1; k <= 200; ++k) {
    t = k * dt;
    const double inc = (v0 + a * t) * dt - 0.5 * a * dt * dt;
    f.update(dt, {inc, -inc, 0.5 * inc}, {1e-8, 1e-8, 1e-8});
  }
  const double v_mid = v0 + a * (t - 0.5 * dt);  // velocity at the middle of the last interval
  CHECK(f.velocity().x() == Approx(v_mid).margin(2e-3));
  CHECK(f.velocity().y() == Approx(-v_mid).margin(2e-3));
  CHECK(f.velocity().z() == Approx(0.5 * v_mid).margin(2e-3));
  CHECK(f.acceleration().x() == Approx(a).margin(0.02));
}

TEST_CASE("On noisy increments at constant velocity the filter averages the noise honestly") {
  ConstantAccelerationFilter f({0.05, 0.05});
  std::mt19937 gen(5);
  const double dt = 0.05, v = 0.3, sigma = 0.003;  // 3 mm per frame: 6 cm/s of noise
  std::normal_distribution<double> n(0.0, sigma);
  double sum2 = 0.0, claimed = 0.0;
  int count = 0;
  for (int k = 0; k < 2000; ++k) {
    f.update(dt, {v * dt + n(gen), n(gen), n(gen) * 0.1}, {sigma * sigma, sigma * sigma, 1e-8});
    if (k > 200) {
      const double e = f.velocity().x() - v;
      sum2 += e * e;
      claimed += f.velocity_variance().x();
      ++count;
    }
  }
  const double rms = std::sqrt(sum2 / count);
  const double claimed_sigma = std::sqrt(claimed / count);
  // A single raw measurement is off by sigma/dt = 0.06 m/s (1 sigma).
  CHECK(rms < 0.5 * sigma / dt);
  // The filter's own uncertainty matches its actual error.
  CHECK(claimed_sigma == Approx(rms).epsilon(0.3));
}

TEST_CASE("Prediction without measurements keeps velocity and grows its uncertainty") {
  ConstantAccelerationFilter f;
  f.update(0.05, {0.01, 0.0, 0.0}, {1e-6, 1e-6, 1e-6});
  const double var0 = f.velocity_variance().x();
  f.predict(0.5);
  CHECK(f.velocity().x() == Approx(0.2));
  CHECK(f.velocity_variance().x() > var0);
  f.reset();
  CHECK_FALSE(f.initialised());
}
