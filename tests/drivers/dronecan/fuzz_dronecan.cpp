// libFuzzer target of the DroneCAN codec: arbitrary frames through the
// reassembler and the message decoders, and arbitrary payloads through the
// decoders directly. Invariants checked on every input (a violation traps):
// a transfer never exceeds kMaxTransferPayload; a decoded NodeStatus
// re-encodes to the same bytes; a decoded message re-encodes to the same size.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "drivers/dronecan/dronecan_codec.hpp"
#include "tests/drivers/dronecan/fuzz_input.hpp"

using namespace drivers::dronecan;

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void decode_all(std::span<const std::uint8_t> p) {
  std::array<std::uint8_t, kMaxTransferPayload> buf{};
  const auto ns = decode_node_status(p);
  if (ns.ok()) {
    check(encode(*ns, buf) == p.size());
    check(std::memcmp(buf.data(), p.data(), p.size()) == 0);
  }
  const auto rm = decode_range_measurement(p);
  if (rm.ok()) check(encode(*rm, buf) == p.size());
  const auto bi = decode_battery_info(p);
  if (bi.ok()) check(encode(*bi, buf) == p.size());
}

constexpr TransferReassembler::Subscription kSubs[] = {
    {kNodeStatusId, kNodeStatusSignature},
    {kBatteryInfoId, kBatteryInfoSignature},
    {kRangeMeasurementId, kRangeMeasurementSignature},
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if (data[0] != 0) {
    decode_all({data + 1, size - 1});
    return 0;
  }
  TransferReassembler r(kSubs, 100 * hal::kNsPerMs);
  std::size_t pos = 1;
  hal::TimeNs t = 0;
  hal::CanFrame f;
  Transfer out;
  RejectReason why{};
  std::uint64_t frames = 0;
  while (fuzz_dronecan::next_frame(data, size, pos, f, t)) {
    ++frames;
    if (r.accept(f, out, why) == TransferReassembler::Outcome::complete) {
      check(out.length <= kMaxTransferPayload);
      decode_all(out.bytes());
    }
  }
  // Every frame is accounted for at most once as complete/rejected/ignored/incomplete;
  // the counters can never exceed what came in (timeouts and interruptions are extra).
  check(r.completed() <= frames);
  check(r.ignored() <= frames);
  return 0;
}
