// libFuzzer target for the estimator log: any bytes must give typed records
// or counted errors, never a crash; every record read must re-encode to the
// bytes it was read from; and replaying whatever was read through a fusion
// core must keep its estimate finite or refuse the inputs (counted).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include "estimation/loop/estimator_log.hpp"

using namespace estimation::loop;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> in(data, size);
  static std::vector<std::uint8_t> buf(kMaxRecordBytes);
  auto rec = std::make_unique<Record>();
  // Record by record from offset 0 (no magic needed) and through the reader.
  std::size_t pos = 0;
  while (pos < size) {
    std::size_t used = 0;
    if (LogReader::decode(in.subspan(pos), *rec, used) != DecodeError::none) {
      ++pos;
      continue;
    }
    if (used == 0 || used > size - pos) __builtin_trap();
    const std::size_t n = encode(*rec, buf);
    if (n != used || std::memcmp(buf.data(), data + pos, n) != 0) __builtin_trap();
    pos += used;
  }
  LogReader reader(in);
  std::uint64_t records = 0;
  while (reader.next(*rec)) ++records;
  if (records != reader.records() || reader.skipped_bytes() > size) __builtin_trap();

  static const estimation::fusion::FusionConfig config = [] {
    estimation::fusion::FusionConfig c;
    c.mirror_heights = true;
    return c;
  }();
  auto core = std::make_unique<estimation::fusion::FusionCore>(config);
  const ReplayResult r = replay_log(in, *core);
  if (r.steps > 0) {
    const auto& e = core->estimate();
    if (e.position_valid && !e.position.allFinite()) __builtin_trap();
  }
  return 0;
}
