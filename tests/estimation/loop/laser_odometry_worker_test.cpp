// The laser worker: scans from the driver's ring, with the attitude at their
// time, through the laser odometer and the mirror heights, into the loop's rings.
#include <catch2/catch.hpp>

#include "tests/estimation/loop/loop_rig.hpp"

using namespace loop_test;

namespace {

// The scenario's scans and attitudes, as they were generated.
struct CaptureSink final : Sink {
  std::vector<ef::AttitudeInput> attitudes;
  std::vector<std::unique_ptr<ef::ScanInput>> scans;
  void attitude(const ef::AttitudeInput& in) override { attitudes.push_back(in); }
  void imu(const ef::ImuInput&) override {}
  void baro(const ef::HeightInput&) override {}
  void scan(const ef::ScanInput& in) override { scans.push_back(std::make_unique<ef::ScanInput>(in)); }
  void camera(const ef::OdometryInput&) override {}
  void tracker(const ef::TrackerInput&) override {}
};

CaptureSink capture(TimeNs duration) {
  CaptureSink c;
  for (const Delivery& d : deliveries(Options{}, duration)) d.push(c);
  std::sort(c.attitudes.begin(), c.attitudes.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  return c;
}

}  // namespace

TEST_CASE("a scan waits for the attitude of its time, then goes with the latest attitude at or before it",
          "[loop][laser]") {
  const CaptureSink c = capture(1 * kSec);
  REQUIRE(c.scans.size() >= 2);
  auto rig = std::make_unique<Rig>(config(Options{}));
  RingSink sink(*rig);
  const ef::ScanInput& first = *c.scans[0];
  sink.scan(first);
  // Attitude up to just before the scan's time: it waits.
  std::size_t k = 0;
  for (; k < c.attitudes.size() && c.attitudes[k].t < first.t; ++k) rig->laser_worker.attitude_in().try_push(c.attitudes[k]);
  CHECK(rig->laser_worker.process_ready() == 0);
  CHECK(rig->laser_worker.counters().waited == 1);
  CHECK(rig->laser.size_approx() == 0);
  CHECK(rig->mirror.size_approx() == 0);
  // The attitude of its time, and one after it: it goes, with that one.
  rig->laser_worker.attitude_in().try_push(c.attitudes[k]);
  rig->laser_worker.attitude_in().try_push(c.attitudes[k + 1]);
  CHECK(rig->laser_worker.process_ready() == 1);
  ef::OdometryInput odo;
  ef::HeightInput h;
  REQUIRE(rig->laser.try_pop(odo));
  REQUIRE(rig->mirror.try_pop(h));
  CHECK(odo.t == first.t);
  CHECK(odo.restart);  // the laser odometer's first scan: the start of its chain
  CHECK(odo.chain_start);
  CHECK(h.t == first.t);
  CHECK(h.valid);
  CHECK(std::abs(h.height - truth(first.t).p.z()) < 0.05);
  // Bit for bit what the front end gives with the attitude at the scan's time.
  REQUIRE(c.attitudes[k].t <= first.t);
  ef::LaserFrontEnd direct(config(Options{}));
  auto converted = std::make_unique<ef::ScanInput>();
  el::to_fusion(rig->scan_buffer, *converted);  // the conversion the worker made
  const ef::LaserOutputs& o = direct.process(*converted, c.attitudes[k].roll, c.attitudes[k].pitch);
  CHECK(o.height.height == h.height);
  CHECK(rig->laser_worker.counters().stale_attitude == 0);
}

TEST_CASE("a scan whose attitude has not come by the next scan goes with the newest one, and is counted",
          "[loop][laser]") {
  const CaptureSink c = capture(1 * kSec);
  auto rig = std::make_unique<Rig>(config(Options{}));
  RingSink sink(*rig);
  rig->laser_worker.attitude_in().try_push(c.attitudes[0]);  // and no more: the autopilot link stopped
  sink.scan(*c.scans[1]);
  CHECK(rig->laser_worker.process_ready() == 0);
  sink.scan(*c.scans[2]);
  CHECK(rig->laser_worker.process_ready() == 1);  // the first goes; the second waits for the third
  CHECK(rig->laser_worker.counters().stale_attitude == 1);
  CHECK(rig->laser.size_approx() == 1);
  CHECK(rig->laser_worker.counters().scans == 2);
}

TEST_CASE("over a flight the worker's increments and heights are fused as the laser's", "[loop][laser]") {
  auto rig = std::make_unique<Rig>(config(Options{}));
  fly(*rig, Options{}, 5 * kSec, [&](const hal::Tick& t) { rig->loop.step(t); });
  const el::LaserWorkerCounters& w = rig->laser_worker.counters();
  CHECK(w.scans >= 48);  // 10 Hz, the last ones still in flight
  CHECK(w.processed == w.scans);
  CHECK(w.valid >= w.processed - 1);  // all but the first
  CHECK(w.stale_attitude == 0);
  CHECK(w.output_full == 0);
  CHECK(rig->loop.counters().laser_forward_dropped == 0);
  const ef::FusedEstimate& e = rig->loop.core().estimate();
  const ef::SourceStatus& laser = e.sources[static_cast<std::size_t>(ef::Source::laser)];
  const ef::SourceStatus& mirror = e.sources[static_cast<std::size_t>(ef::Source::mirror_height)];
  CHECK(laser.active);
  CHECK(laser.used >= 40);
  CHECK(mirror.active);
  CHECK(mirror.used >= 40);
  CHECK(e.late_inputs == 0);
  CHECK(std::abs(e.position.z() - truth(e.t).p.z()) < 0.05);
}
