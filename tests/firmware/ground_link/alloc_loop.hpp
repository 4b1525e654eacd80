#pragma once
// What the allocation tests of the ground link over its real backends (UDP,
// a serial tty) share: a sink that accepts every command and mission, the
// ground station's frames, its decoder that counts the vehicle's frames by
// message id, and the signed-command loop of link steps 10 ms apart. The loop
// and the drain allocate nothing themselves (templates, no std::function), so
// they may run inside an AllocationCounter's count.
#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/mavlink/mavlink_messages.hpp"
#include "firmware/ground_link/ground_link.hpp"
#include "hal/time.hpp"

namespace ground_link_alloc {

namespace ml = drivers::mavlink;

inline constexpr std::int64_t kUnixNs = 1'750'000'000LL * 1'000'000'000LL;

// The shared key, set on the link and on the ground station.
inline ml::SigningKey key() {
  ml::SigningKey k;
  k.fill(0x5A);
  return k;
}

inline firmware::GroundLinkConfig signed_config() {
  firmware::GroundLinkConfig cfg;
  cfg.have_key = true;
  cfg.key = key();
  return cfg;
}

// The loop's inputs at its start: t = 1 s, a Unix time, a valid position.
inline firmware::GroundLinkInputs first_inputs() {
  firmware::GroundLinkInputs in;
  in.now = hal::kNsPerS;
  in.unix_ns = kUnixNs;
  in.position_valid = true;
  return in;
}

// Accepts every command and every mission offered (handed over at the next ask).
struct CountingSink final : firmware::CommandSink {
  int n = 0;
  int offers = 0;
  bool pending = false;
  firmware::CommandOutcome submit(firmware::GroundCommand, const firmware::CommandArgs&) noexcept override {
    ++n;
    return firmware::CommandOutcome::accepted;
  }
  control::MissionLimits mission_limits() const noexcept override { return {}; }
  bool offer_mission(const control::Mission*) noexcept override {
    ++offers;
    pending = true;
    return true;
  }
  firmware::HandoverState handover() noexcept override {
    const bool was = pending;
    pending = false;
    return was ? firmware::HandoverState::accepted : firmware::HandoverState::refused;
  }
  void set_current_waypoint(int) noexcept override {}
};

// A ground station's frame (system 255, component 190) into out, at most
// ml::kMaxFrameBytes; returns its size.
template <class M>
std::size_t encode_gcs(const M& m, ml::Signer* signer, std::uint8_t seq, std::uint8_t* out) {
  ml::FrameHeader h;
  h.seq = seq;
  h.system_id = 255;
  h.component_id = 190;
  return ml::encode(m, h, out, ml::kMaxFrameBytes, signer);
}

// The ground station: signs with the key, and decodes what reached it,
// counting the vehicle's frames by message id.
struct GroundStation {
  ml::Signer signer;
  ml::MavlinkDecoder d;
  std::array<std::size_t, 256> by_id{};
  std::array<std::uint8_t, 2048> buf{};

  GroundStation() {
    signer.key = key();
    signer.timestamp = ml::signing_timestamp_from_unix_ns(kUnixNs);
    d.set_signing_key(key());
  }
  // Decodes all that read(buf, capacity) gives (bytes; 0 when nothing is
  // there). datagrams: each read is a whole datagram, its frames end with it.
  template <class Read>
  void drain(Read read, bool datagrams) {
    for (;;) {
      const std::size_t n = read(buf.data(), buf.size());
      if (n == 0) return;
      for (std::size_t i = 0; i < n; ++i)
        for (auto e = d.feed(buf[i]); e != ml::MavlinkEvent::none; e = d.next())
          if (e == ml::MavlinkEvent::frame) ++by_id[d.frame().msgid & 0xFF];
      if (datagrams) {
        while (d.flush() != ml::MavlinkEvent::none) {
        }
      }
    }
  }
};

// The signed-command loop: `steps` link steps 10 ms apart on in's clocks
// (now and unix_ns); before step i, send(i) writes what the ground station
// sends then; after each step, after().
template <class Send, class After>
void run_steps(firmware::GroundLink& link, firmware::GroundLinkInputs& in, int steps, Send send, After after) {
  for (int i = 0; i < steps; ++i) {
    in.now += 10 * hal::kNsPerMs;
    in.unix_ns += 10 * hal::kNsPerMs;
    send(i);
    link.step(in);
    after();
  }
}

}  // namespace ground_link_alloc
