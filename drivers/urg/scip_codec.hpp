#pragma once
// SCIP 2.0, the Hokuyo URG command protocol, as a pure codec: commands to
// bytes, and bytes (fed one at a time, as they arrive) to typed replies. No
// I/O, no heap, never throws; every rejected line is an error of a kind
// (ScipError), counted by kind, after which the decoder resynchronises on the
// next reply. Errors follow the codecs' idiom of hal/kit/result.hpp.
//
// Reply layout: echo LF, status (2 chars + sum) LF, data lines (each ending in
// its sum character) LF..., and an empty line. Info replies (VV, PP, II) carry
// "NAME:value;S" lines whose sum leaves out the ';'. Scan replies (MD, MS,
// GD, GS) start their data with a 4-char timestamp line.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hal/kit/result.hpp"

namespace drivers::urg {

enum class ScipError : std::uint8_t {
  none = 0,
  line_too_long,     // a line longer than any SCIP line: lost LF or garbage
  garbage,         // a line where an echo was expected that is no command echo
  bad_status,       // status line of the wrong length
  bad_status_sum,
  bad_data_sum,
  bad_info_line,     // info line without ';' and sum, or its sum wrong
  short_data_line,   // a data line of < 64 chars that is not the last, or one glued to an echo: a cut line
  bad_timestamp,    // scan reply whose first data line is not a 4-char timestamp
  too_much_data,     // more data than any scan can hold
  count
};
inline constexpr std::size_t kScipErrorCount = static_cast<std::size_t>(ScipError::count);
const char* to_string(ScipError e) noexcept;

// Sum character of a line: low 6 bits of the byte sum, plus 0x30.
char scip_sum(std::string_view chars) noexcept;
// n-char encoding (n = 2, 3 or 4): 6 bits per char, most significant first.
// Returns false if out has fewer than n chars or v does not fit.
bool scip_encode(std::uint32_t v, int n, char* out) noexcept;
// Decodes one n-char value; false on a char outside 0x30..0x6F.
bool scip_decode(std::string_view chars, std::uint32_t& v) noexcept;
// Decodes consecutive n-char values from chars into out. Returns the number of
// values, or -1 if chars is not a whole number of values, a char is invalid or
// out is too small.
int scip_decode_values(std::string_view chars, int n, std::uint32_t* out, std::size_t capacity) noexcept;

inline constexpr std::size_t kScipMaxLine = 160;  // 64 data + sum; room for a cut line glued to an echo
inline constexpr std::size_t kScipMaxEcho = 48;
inline constexpr std::size_t kScipMaxData = 4 * 1088;   // 1081 steps of 4 chars would fit; URG-04LX: 769*3
inline constexpr std::size_t kScipMaxInfoLines = 16;
inline constexpr std::size_t kScipCharsPerLine = 64;

struct ScipReply {
  std::array<char, kScipMaxEcho> echo{};
  std::uint8_t echo_len = 0;
  std::array<char, 2> status{};
  std::uint8_t status_len = 0;  // 2, or 1 for a SCIP 1.1 answer ("0")
  bool has_timestamp = false;
  std::uint32_t timestamp_ms = 0;  // 24-bit sensor time
  // Data lines without their sums, concatenated (values may straddle lines).
  std::array<char, kScipMaxData> data{};
  std::uint16_t data_len = 0;
  // Info replies: each line's "NAME:value" as an offset/length into data.
  std::array<std::uint16_t, kScipMaxInfoLines> line_offset{};
  std::array<std::uint8_t, kScipMaxInfoLines> line_len{};
  std::uint8_t line_count = 0;

  std::string_view echo_view() const noexcept { return {echo.data(), echo_len}; }
  std::string_view symbol() const noexcept { return echo_view().substr(0, 2); }
  std::string_view status_view() const noexcept { return {status.data(), status_len}; }
  std::string_view data_view() const noexcept { return {data.data(), data_len}; }
  // Two decimal digits as a number ("99" -> 99), else -1 ("0E", "0").
  int status_number() const noexcept;
  // The value of an info line "NAME:value" (empty view if absent).
  std::string_view info(std::string_view name) const noexcept;
};

enum class ScipEvent : std::uint8_t { none, reply, error };

class ScipDecoder {
 public:
  // Feeds one byte. kReply: reply() holds a whole reply until the next feed.
  // kError: last_error() says why; the decoder is resynchronising.
  ScipEvent feed(std::uint8_t byte) noexcept;
  const ScipReply& reply() const noexcept { return reply_; }
  ScipError last_error() const noexcept { return last_error_; }
  // The last error as the house Error ("scip: <kind>"), made on demand.
  hal::kit::Error error() const noexcept { return hal::kit::codec_error(last_error_, "scip"); }
  // While resynchronising, a line that ends with this echo starts a reply
  // (garbage glued to the front of a reply costs only that reply). Up to
  // kScipMaxEcho chars; empty disables.
  void expect_echo(std::string_view echo) noexcept;
  // Forget any half-received reply (the driver timed out or reopened the port).
  void reset() noexcept;

  std::uint64_t replies() const noexcept { return replies_; }
  std::uint64_t lines() const noexcept { return lines_; }
  std::uint64_t errors(ScipError e) const noexcept { return errors_[static_cast<std::size_t>(e)]; }
  const std::array<std::uint64_t, kScipErrorCount>& error_counts() const noexcept { return errors_; }
  std::uint64_t resyncs() const noexcept { return resyncs_; }

 private:
  enum class State : std::uint8_t { echo, status, data, resync };
  ScipEvent on_line(std::string_view line) noexcept;
  ScipEvent fail(ScipError e) noexcept;
  bool matches_expected_echo(std::string_view line) const noexcept;
  void start_reply(std::string_view echo) noexcept;
  bool is_info_reply() const noexcept;
  bool is_scan_reply() const noexcept;

  State state_ = State::echo;
  std::array<char, kScipMaxLine> line_{};
  std::size_t line_len_ = 0;
  bool overflow_ = false;
  bool last_data_line_short_ = false;
  std::uint16_t data_lines_ = 0;
  std::array<char, kScipMaxEcho> expected_{};
  std::uint8_t expected_len_ = 0;
  ScipReply reply_;
  ScipError last_error_ = ScipError::none;
  std::uint64_t replies_ = 0;
  std::uint64_t lines_ = 0;
  std::uint64_t resyncs_ = 0;
  std::array<std::uint64_t, kScipErrorCount> errors_{};
};

// Command encoders: write the command and its LF into out; return the length
// or 0 if out is too small or a parameter is out of range.
std::size_t scip_encode_command(std::string_view body, char* out, std::size_t capacity) noexcept;
// MD (3-char ranges) or MS (2-char): start/end step (4 digits), cluster (2),
// scan interval (1), number of scans (2, 0 = unlimited).
std::size_t scip_encode_md(bool two_char, int start, int end, int cluster, int interval, int scans, char* out,
                           std::size_t capacity) noexcept;

}  // namespace drivers::urg
