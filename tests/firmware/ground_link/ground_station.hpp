#pragma once
// The ground station of the tests: the MAVLink codec on the other side of an
// in-process datagram pair (and the pair itself). Test code: it allocates.
#include <deque>
#include <vector>

#include "drivers/mavlink/mavlink_messages.hpp"
#include "hal/datagram_port.hpp"

namespace test_ground_link {

namespace ml = drivers::mavlink;

// Datagrams both ways; the vehicle's end is a hal::DatagramPort.
struct Wire {
  std::deque<std::vector<std::uint8_t>> to_vehicle, to_gcs;
};

class VehiclePort final : public hal::DatagramPort {
 public:
  explicit VehiclePort(Wire& w) : w_(w) {}
  hal::DatagramResult send(const std::uint8_t* data, std::size_t n) noexcept override {
    hal::DatagramResult r;
    if (refuse_sends) {
      r.error = hal::DatagramError::would_block;
      return r;
    }
    w_.to_gcs.emplace_back(data, data + n);
    r.bytes = n;
    return r;
  }
  hal::DatagramResult receive(std::uint8_t* buffer, std::size_t capacity) noexcept override {
    hal::DatagramResult r;
    if (w_.to_vehicle.empty()) {
      r.error = hal::DatagramError::would_block;
      return r;
    }
    auto d = std::move(w_.to_vehicle.front());
    w_.to_vehicle.pop_front();
    if (d.size() > capacity) {
      r.error = hal::DatagramError::truncated;
      return r;
    }
    std::copy(d.begin(), d.end(), buffer);
    r.bytes = d.size();
    return r;
  }
  bool has_peer() const noexcept override { return true; }
  hal::DatagramAddress peer() const noexcept override { return {0x7F000001, 14550}; }
  bool is_open() const noexcept override { return true; }
  bool refuse_sends = false;

 private:
  Wire& w_;
};

struct Gcs {
  explicit Gcs(Wire& w) : wire(w) {}
  Wire& wire;
  ml::MavlinkDecoder decoder;
  ml::Signer signer;
  std::uint8_t seq = 0;
  std::vector<ml::Frame> frames;

  template <class M>
  std::vector<std::uint8_t> encode(const M& m, bool sign, std::uint8_t sysid = 255) {
    ml::FrameHeader h;
    h.seq = seq++;
    h.system_id = sysid;
    h.component_id = 190;  // MAV_COMP_ID_MISSIONPLANNER
    std::vector<std::uint8_t> out(ml::kMaxFrameBytes);
    out.resize(ml::encode(m, h, out.data(), out.size(), sign ? &signer : nullptr));
    return out;
  }
  template <class M>
  void send(const M& m, bool sign, std::uint8_t sysid = 255) {
    wire.to_vehicle.push_back(encode(m, sign, sysid));
  }
  void heartbeat() {
    ml::Heartbeat hb;
    hb.type = 6;       // MAV_TYPE_GCS
    hb.autopilot = 8;  // MAV_AUTOPILOT_INVALID
    send(hb, false);
  }
  // Decodes every datagram the vehicle sent (one frame each).
  void drain() {
    while (!wire.to_gcs.empty()) {
      const auto d = std::move(wire.to_gcs.front());
      wire.to_gcs.pop_front();
      for (std::uint8_t b : d) {
        for (auto e = decoder.feed(b); e != ml::MavlinkEvent::none; e = decoder.next()) {
          if (e == ml::MavlinkEvent::frame) frames.push_back(decoder.frame());
        }
      }
      for (auto e = decoder.flush(); e != ml::MavlinkEvent::none; e = decoder.flush()) {
        if (e == ml::MavlinkEvent::frame) frames.push_back(decoder.frame());
      }
    }
  }
  template <class M>
  std::vector<M> all() const {
    std::vector<M> out;
    for (const auto& f : frames) {
      M m;
      if (ml::decode(f, m)) out.push_back(m);
    }
    return out;
  }
  std::size_t count(std::uint32_t msgid) const {
    std::size_t n = 0;
    for (const auto& f : frames) n += f.msgid == msgid;
    return n;
  }
};

}  // namespace test_ground_link
