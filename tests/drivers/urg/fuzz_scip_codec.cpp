// libFuzzer target for the SCIP 2.0 codec: any bytes, in any split, must give
// typed results, never a crash, a hang or an out-of-bounds access.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "drivers/urg/scan_clock.hpp"
#include "drivers/urg/scip_codec.hpp"

using namespace drivers::urg;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ScipDecoder d;
  // The first byte picks an expected echo, as the driver sets one.
  if (size > 0) {
    static const char* const kEchoes[] = {"", "MD0044072501000", "QT", "VV", "PP", "SCIP2.0", "MS0000076801000"};
    d.expect_echo(kEchoes[data[0] % 7]);
  }
  static std::uint32_t values[kScipMaxData];
  ScanClock clock;
  hal::TimeNs host = 0;
  std::uint64_t replies = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const ScipEvent e = d.feed(data[i]);
    if (e == ScipEvent::reply) {
      ++replies;
      const ScipReply& r = d.reply();
      if (r.data_len > kScipMaxData || r.echo_len > kScipMaxEcho || r.line_count > kScipMaxInfoLines) __builtin_trap();
      for (int n = 2; n <= 4; ++n) {
        const int k = scip_decode_values(r.data_view(), n, values, kScipMaxData);
        if (k > static_cast<int>(kScipMaxData)) __builtin_trap();
      }
      (void)r.info("DMAX");
      (void)r.status_number();
      if (r.has_timestamp) {
        host += 100 * hal::kNsPerMs + static_cast<hal::TimeNs>(data[i]) * hal::kNsPerUs;
        if (clock.map(r.timestamp_ms, host) > host) __builtin_trap();
      }
    } else if (e == ScipEvent::error && d.last_error() == ScipError::none) {
      __builtin_trap();
    }
  }
  std::uint64_t errors = 0;
  for (const std::uint64_t c : d.error_counts()) errors += c;
  if (replies != d.replies() || errors > d.lines()) __builtin_trap();
  // Encoders with parameters from the input.
  if (size >= 6) {
    char out[32];
    const std::size_t n = scip_encode_md((data[1] & 1) != 0, data[2] * 40, data[3] * 40, data[4], data[5] % 12,
                                         data[1] >> 1, out, sizeof out);
    if (n > sizeof out) __builtin_trap();
  }
  return 0;
}
