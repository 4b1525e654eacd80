#pragma once
// The rig of the ground-link tests: the vehicle's GroundLink on one end of an
// in-process datagram pair, the test ground station (ground_station.hpp) on
// the other, and a flight side that records what it was asked and answers as
// the control loop would. Test code: it allocates.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "firmware/ground_link/ground_link.hpp"
#include "tests/firmware/ground_link/ground_station.hpp"

namespace test_ground_link {

constexpr std::int64_t kUnixNs = 1'750'000'000LL * 1'000'000'000LL;  // mid 2025
constexpr hal::TimeNs kMs = hal::kNsPerMs;

inline ml::SigningKey vehicle_key() {
  ml::SigningKey k;
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0xA0 + i);
  return k;
}

// The flight's side: records each command and answers `answer`; adopts each
// mission (or clear) it is offered unless `flying`, one hand-over at a time.
struct RecordingSink final : firmware::CommandSink {
  std::vector<firmware::GroundCommand> got;
  firmware::CommandOutcome answer = firmware::CommandOutcome::accepted;
  control::MissionLimits limits{};
  std::vector<control::Mission> adopted;
  int clears = 0;
  bool pending = false;
  bool flying = false;  // the flight refuses the hand-over (armed)
  std::vector<int> current;

  std::vector<firmware::CommandArgs> args;
  // answer kPending: poll() says `later` (kPending until the test sets it).
  firmware::CommandAnswer later{firmware::CommandOutcome::pending, firmware::CommandDenial::none};
  int polls = 0;
  firmware::CommandOutcome submit(firmware::GroundCommand c, const firmware::CommandArgs& a) noexcept override {
    got.push_back(c);
    args.push_back(a);
    return answer;
  }
  firmware::CommandAnswer poll() noexcept override {
    ++polls;
    return later;
  }
  control::MissionLimits mission_limits() const noexcept override { return limits; }
  bool offer_mission(const control::Mission* m) noexcept override {
    if (pending) return false;
    pending = true;
    if (!flying) {
      if (m == nullptr) {
        ++clears;
      } else {
        adopted.push_back(*m);
      }
    }
    return true;
  }
  firmware::HandoverState handover() noexcept override {
    if (!pending) return firmware::HandoverState::refused;
    pending = false;
    return flying ? firmware::HandoverState::refused : firmware::HandoverState::accepted;
  }
  void set_current_waypoint(int waypoint) noexcept override { current.push_back(waypoint); }
};

// The vehicle keyed with vehicle_key(), default rates, no reference point.
inline firmware::GroundLinkConfig keyed() {
  firmware::GroundLinkConfig c;
  c.have_key = true;
  c.key = vehicle_key();
  return c;
}

// The ground station signs with the vehicle's key on link 3; the clocks start
// at 1 s (monotonic) and kUnixNs (wall) and advance together with each step.
struct Rig {
  explicit Rig(firmware::GroundLinkConfig c = keyed()) : port(wire), gcs(wire), link(c, port, sink, &tracker) {
    gcs.signer.key = vehicle_key();
    gcs.signer.link_id = 3;
    gcs.signer.timestamp = ml::signing_timestamp_from_unix_ns(kUnixNs);
    gcs.decoder.set_signing_key(vehicle_key());
    in.unix_ns = kUnixNs;
    in.now = 1 * hal::kNsPerS;
  }
  // One cycle of the vehicle's endpoint, then the ground station reads what it sent.
  void step(hal::TimeNs dt = 10 * kMs) {
    link.step(in);
    gcs.drain();
    in.now += dt;
    in.unix_ns += dt;
  }
  Wire wire;
  VehiclePort port;
  Gcs gcs;
  RecordingSink sink;
  hal::SpscRing<estimation::fusion::TrackerInput> tracker{16};
  firmware::GroundLink link;
  firmware::GroundLinkInputs in;
};

}  // namespace test_ground_link
