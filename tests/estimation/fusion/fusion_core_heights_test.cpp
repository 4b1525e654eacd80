// The fusion's vertical channel on the synthetic flight (fusion_scenario.hpp):
// a low plate under the path, the validity of a height that runs away, and
// inputs that contradict themselves or the others (issue 17 part 5).
#include "estimation/fusion/fusion_core.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <functional>

#include "tests/estimation/fusion/fusion_scenario.hpp"

using namespace fusion_test;
using estimation::fusion::FusionConfig;
using estimation::fusion::InputFault;
using estimation::fusion::Source;

namespace {

const estimation::fusion::SourceStatus& status(const Record& r, Source s) {
  return r.est.sources[static_cast<std::size_t>(s)];
}

Options odometers_only() {
  Options o;
  o.tracker = false;
  return o;
}

// A 10 cm plate, 0.6 m square, across the ellipse where the vehicle passes
// at about 3.1-5.0 s (0.5 m/s, the mirrors' footprints a few cm either side
// of the body, so it is met by one sector before the other).
Options over_a_plate(Options o = odometers_only()) {
  o.plates.push_back({5.47, 6.07, 1.14, 1.74, 0.10});
  return o;
}

// The largest difference of the fused heights of two runs of the same flight.
double max_height_difference(const std::vector<Record>& a, const std::vector<Record>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    m = std::max(m, std::abs(a[i].est.position.z() - b[i].est.position.z()));
  return m;
}

bool seen(const Record& r, InputFault f) { return (r.est.checks.faults_seen & (1u << static_cast<unsigned>(f))) != 0; }

}  // namespace

TEST_CASE("a low plate under the path is a step of the floor: the fused height moves by under 2.5 cm, not 10",
          "[fusion][core][heights]") {
  const auto flat = run(odometers_only(), 10 * kSec);
  const auto plate = run(over_a_plate(), 10 * kSec);
  const double moved = max_height_difference(flat, plate);
  INFO("fused height moved by " << moved << " m over the plate");
  CHECK(moved < 0.025);
  CHECK(max_height_error(plate, 1 * kSec, 10 * kSec) < max_height_error(flat, 1 * kSec, 10 * kSec) + 0.02);
  // On and off (each sector may step on its own: two or four steps), counted.
  const Record& end = plate.back();
  CHECK(end.est.checks.floor_steps >= 2);
  CHECK(status(end, Source::mirror_height).floor_steps == end.est.checks.floor_steps);
  CHECK(status(end, Source::mirror_height).floor_level == 0.0);  // off the plate again
  // Over the plate the floor under the mirrors is the plate's top.
  double level = 0;
  for (const Record& r : plate) level = std::max(level, status(r, Source::mirror_height).floor_level);
  CHECK(level == Approx(0.10).margin(0.03));
  CHECK(status(end, Source::mirror_height).active);
  CHECK(end.est.reset_count == flat.back().est.reset_count);  // no re-anchoring on the plate
  // The flat floor has no steps, though the vehicle climbs and sinks.
  CHECK(flat.back().est.checks.floor_steps == 0);

  // Without the rule the plate pulls the height down (what the test guards).
  Options off = over_a_plate();
  off.configure = [](FusionConfig& c) { c.floor_step_min = 0.0; };
  const auto pulled = run(off, 10 * kSec);
  INFO("without the floor steps: " << max_height_difference(flat, pulled) << " m");
  CHECK(max_height_difference(flat, pulled) > 0.03);
}

TEST_CASE("plates of 5.5 to 10 cm, met by one sector before the other, move the fused height by under 2 cm",
          "[fusion][core][heights]") {
  // The renders' plate heights (5.5, 8.3 cm) and the synthetic 10 cm; each
  // against the same flight without the plate, in the same configuration.
  auto moved = [](double height, const std::function<void(FusionConfig&)>& configure) {
    Options o = odometers_only();
    o.configure = configure;
    const auto flat = run(o, 10 * kSec);
    o.plates.push_back({5.47, 6.07, 1.14, 1.74, height});
    const auto plate = run(o, 10 * kSec);
    CHECK(plate.back().est.checks.floor_steps >= 2);
    return max_height_difference(flat, plate);
  };
  for (double height : {0.055, 0.083, 0.10}) {
    const double m = moved(height, {});
    INFO("a " << height << " m plate moved the fused height by " << m << " m");
    CHECK(m < 0.02);
  }
  // Before (sectors averaged within 8 cm, the mirror heights' sigma 3 cm):
  // the 5.5 cm plate's edge came in as two half steps, one fused.
  const double before = moved(0.055, [](FusionConfig& c) {
    c.mirror.sector_agreement = 0.08;
    c.mirror_height_sigma = 0.03;
  });
  INFO("with the sectors averaged within 8 cm and a 3 cm sigma: " << before << " m");
  CHECK(before > 0.025);
}

TEST_CASE("a plate held under the vehicle longer than the hold is the floor: the height re-anchors on it",
          "[fusion][core][heights]") {
  Options o = over_a_plate();
  o.configure = [](FusionConfig& c) { c.floor_step_hold = 500 * kMs; };
  const auto rs = run(o, 10 * kSec);
  CHECK(rs.back().est.reset_count >= 1);
  CHECK(status(rs.back(), Source::mirror_height).floor_level == 0.0);
}

TEST_CASE("an accelerometer in the sFly sign convention (-g on z) is refused with its reason and the height holds",
          "[fusion][core][heights][checks]") {
  Options o = odometers_only();
  o.accel_z_negated = true;
  const auto rs = run(o, 10 * kSec);
  const Record& end = rs.back();
  CHECK(end.est.checks.imu == InputFault::accel_sign);
  CHECK(seen(end, InputFault::accel_sign));
  CHECK(end.est.checks.imu_refused >= 980);  // every sample fused in the 10 s at 100 Hz
  CHECK_FALSE(end.est.imu_ok);
  CHECK(std::strstr(estimation::fusion::to_string(InputFault::accel_sign), "-g") != nullptr);
  CHECK(max_height_error(rs, 0, 10 * kSec) < 0.2);  // on the constant-velocity model
  CHECK(end.est.height_valid);
}

TEST_CASE("a height that runs away makes the estimate invalid, whatever x-y says", "[fusion][core][heights]") {
  // The accelerometer's check switched off, so its -g drives the height away.
  Options o = odometers_only();
  o.accel_z_negated = true;
  o.configure = [](FusionConfig& c) { c.accel_sign_fraction = 1e9; };
  const auto rs = run(o, 6 * kSec);
  std::size_t away = 0, away_valid = 0;
  for (const Record& r : rs) {
    if (std::abs(r.est.position.z() - r.truth.p.z()) < 0.5) continue;
    ++away;
    if (r.est.position_valid || r.est.height_valid || r.est.vertical_valid) ++away_valid;
  }
  INFO(away << " cycles with the height 0.5 m or more off, " << away_valid << " of them claimed valid");
  CHECK(away > 300);
  // Claimed valid only while the heights are still being dropped (5 refused
  // scans, and the timeout after the last one fused).
  CHECK(away_valid <= 80);
  CHECK_FALSE(rs.back().est.position_valid);
  CHECK_FALSE(rs.back().est.vertical_valid);
  CHECK(max_horizontal_error(rs, 0, 6 * kSec) < 0.3);  // x-y itself was fine
}

TEST_CASE("a gyro with the wrong sign disagrees with the attitude stream and is refused with its reason",
          "[fusion][core][checks]") {
  Options o = odometers_only();
  o.gyro_factor = -1.0;
  const auto rs = run(o, 15 * kSec);
  CHECK(rs.back().est.checks.imu == InputFault::gyro_attitude);
  CHECK(rs.back().est.checks.imu_refused > 0);
  Options deg = odometers_only();
  deg.gyro_factor = 180.0 / kPi;  // degrees per second taken for radians
  CHECK(run(deg, 15 * kSec).back().est.checks.imu == InputFault::gyro_attitude);
}

TEST_CASE("sound inputs raise no input fault", "[fusion][core][checks]") {
  const auto rs = run(Options{}, 30 * kSec);
  CHECK(rs.back().est.checks.faults_seen == 0);
  CHECK(rs.back().est.checks.imu_refused == 0);
  CHECK(rs.back().est.checks.heights_contradicting == 0);
  for (const Record& r : rs) REQUIRE(r.est.checks.imu == InputFault::none);
}

TEST_CASE("a rangefinder 3 m off the mirror heights and the baro is refused as contradicting, never re-anchored on",
          "[fusion][core][heights][checks]") {
  Options o = odometers_only();
  o.rangefinder_offset = 3.0;
  const auto rs = run(o, 10 * kSec);
  const Record& end = rs.back();
  CHECK(seen(end, InputFault::height_contradicts));
  CHECK(end.est.checks.heights_contradicting > 150);  // nearly all of its 200 readings
  CHECK(status(end, Source::rangefinder).used == 0);
  CHECK(end.est.reset_count == 0);
  CHECK(max_height_error(rs, 0, 10 * kSec) < 0.06);
  // A rangefinder that agrees is fused.
  Options good = odometers_only();
  good.rangefinder_offset = 0.0;
  const auto g = run(good, 10 * kSec);
  CHECK(status(g.back(), Source::rangefinder).used > 150);
  CHECK(g.back().est.checks.heights_contradicting == 0);
}
