#include "drivers/urg/scip_codec.hpp"

#include <cstdio>

namespace drivers::urg {

const char* to_string(ScipError e) noexcept {
  switch (e) {
    case ScipError::none: return "none";
    case ScipError::line_too_long: return "line too long";
    case ScipError::garbage: return "garbage";
    case ScipError::bad_status: return "bad status line";
    case ScipError::bad_status_sum: return "bad status sum";
    case ScipError::bad_data_sum: return "bad data sum";
    case ScipError::bad_info_line: return "bad info line";
    case ScipError::short_data_line: return "short data line";
    case ScipError::bad_timestamp: return "bad timestamp";
    case ScipError::too_much_data: return "too much data";
    case ScipError::count: break;
  }
  return "?";
}

char scip_sum(std::string_view chars) noexcept {
  unsigned sum = 0;
  for (const char c : chars) sum += static_cast<unsigned char>(c);
  return static_cast<char>((sum & 0x3Fu) + 0x30u);
}

bool scip_encode(std::uint32_t v, int n, char* out) noexcept {
  if (n < 2 || n > 4) return false;
  if (v >= (1u << (6 * n))) return false;
  for (int i = n - 1; i >= 0; --i) {
    out[i] = static_cast<char>((v & 0x3Fu) + 0x30u);
    v >>= 6;
  }
  return true;
}

bool scip_decode(std::string_view chars, std::uint32_t& v) noexcept {
  std::uint32_t acc = 0;
  for (const char c : chars) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x30 || u > 0x6F) return false;
    acc = (acc << 6) | (u - 0x30u);
  }
  v = acc;
  return true;
}

int scip_decode_values(std::string_view chars, int n, std::uint32_t* out, std::size_t capacity) noexcept {
  if (n < 2 || n > 4) return -1;
  const auto width = static_cast<std::size_t>(n);
  if (chars.size() % width != 0) return -1;
  const std::size_t count = chars.size() / width;
  if (count > capacity) return -1;
  for (std::size_t i = 0; i < count; ++i) {
    if (!scip_decode(chars.substr(i * width, width), out[i])) return -1;
  }
  return static_cast<int>(count);
}

int ScipReply::status_number() const noexcept {
  if (status_len != 2) return -1;
  const char a = status[0];
  const char b = status[1];
  if (a < '0' || a > '9' || b < '0' || b > '9') return -1;
  return (a - '0') * 10 + (b - '0');
}

std::string_view ScipReply::info(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < line_count; ++i) {
    const std::string_view line(data.data() + line_offset[i], line_len[i]);
    if (line.size() > name.size() && line.substr(0, name.size()) == name && line[name.size()] == ':') {
      return line.substr(name.size() + 1);
    }
  }
  return {};
}

void ScipDecoder::expect_echo(std::string_view echo) noexcept {
  const std::size_t n = echo.size() < kScipMaxEcho ? echo.size() : kScipMaxEcho;
  for (std::size_t i = 0; i < n; ++i) expected_[i] = echo[i];
  expected_len_ = static_cast<std::uint8_t>(n);
}

void ScipDecoder::reset() noexcept {
  state_ = State::echo;
  line_len_ = 0;
  overflow_ = false;
}

ScipEvent ScipDecoder::feed(std::uint8_t byte) noexcept {
  if (byte != '\n') {
    if (line_len_ < kScipMaxLine) {
      line_[line_len_++] = static_cast<char>(byte);
    } else {
      overflow_ = true;
    }
    return ScipEvent::none;
  }
  ++lines_;
  const std::string_view line(line_.data(), line_len_);
  const bool overflowed = overflow_;
  line_len_ = 0;
  overflow_ = false;
  if (overflowed) {
    // The tail of an overlong line may still be an echo the driver waits for,
    // but its head is lost: we cannot tell, so drop it and resynchronise.
    return fail(ScipError::line_too_long);
  }
  return on_line(line);
}

ScipEvent ScipDecoder::fail(ScipError e) noexcept {
  last_error_ = e;
  ++errors_[static_cast<std::size_t>(e)];
  if (state_ != State::resync) ++resyncs_;
  state_ = State::resync;
  return ScipEvent::error;
}

bool ScipDecoder::matches_expected_echo(std::string_view line) const noexcept {
  if (expected_len_ == 0 || line.size() < expected_len_) return false;
  return line.substr(line.size() - expected_len_) == std::string_view(expected_.data(), expected_len_);
}

void ScipDecoder::start_reply(std::string_view echo) noexcept {
  for (std::size_t i = 0; i < echo.size(); ++i) reply_.echo[i] = echo[i];
  reply_.echo_len = static_cast<std::uint8_t>(echo.size());
  reply_.status_len = 0;
  reply_.has_timestamp = false;
  reply_.timestamp_ms = 0;
  reply_.data_len = 0;
  reply_.line_count = 0;
  data_lines_ = 0;
  last_data_line_short_ = false;
  state_ = State::status;
}

bool ScipDecoder::is_info_reply() const noexcept {
  const std::string_view s = reply_.symbol();
  return s == "VV" || s == "PP" || s == "II";
}

bool ScipDecoder::is_scan_reply() const noexcept {
  const std::string_view s = reply_.symbol();
  return s == "MD" || s == "MS" || s == "GD" || s == "GS";
}

namespace {
bool looks_like_echo(std::string_view line) noexcept {
  if (line.empty() || line.size() > kScipMaxEcho) return false;
  if (line[0] < 'A' || line[0] > 'Z') return false;
  for (const char c : line) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u > 0x7E) return false;
  }
  return true;
}
}  // namespace

ScipEvent ScipDecoder::on_line(std::string_view line) noexcept {
  switch (state_) {
    case State::resync:
      if (line.empty()) {
        state_ = State::echo;  // the broken reply has ended
      } else if (matches_expected_echo(line)) {
        start_reply(line.substr(line.size() - expected_len_));
      }
      return ScipEvent::none;

    case State::echo:
      if (line.empty()) return ScipEvent::none;  // a stray LF between replies
      if (matches_expected_echo(line)) {
        if (line.size() == expected_len_) {
          start_reply(line);
          return ScipEvent::none;
        }
        // Garbage glued to the front of the echo: count it, keep the reply.
        const ScipEvent e = fail(ScipError::garbage);
        start_reply(line.substr(line.size() - expected_len_));
        return e;
      }
      if (looks_like_echo(line)) {
        start_reply(line);
        return ScipEvent::none;
      }
      return fail(ScipError::garbage);

    case State::status:
      if (line.size() == 1) {  // SCIP 1.1 answers "0" to "SCIP2.0"
        reply_.status[0] = line[0];
        reply_.status_len = 1;
      } else if (line.size() == 3) {
        if (scip_sum(line.substr(0, 2)) != line[2]) return fail(ScipError::bad_status_sum);
        reply_.status[0] = line[0];
        reply_.status[1] = line[1];
        reply_.status_len = 2;
      } else {
        return fail(ScipError::bad_status);
      }
      state_ = State::data;
      return ScipEvent::none;

    case State::data: {
      if (line.empty()) {
        state_ = State::echo;
        ++replies_;
        return ScipEvent::reply;
      }
      if (matches_expected_echo(line)) {
        // The reply was cut and the next one's echo follows its last bytes.
        const ScipEvent e = fail(ScipError::short_data_line);
        start_reply(line.substr(line.size() - expected_len_));
        return e;
      }
      std::string_view payload;
      if (is_info_reply()) {
        if (line.size() < 3 || line[line.size() - 2] != ';') return fail(ScipError::bad_info_line);
        payload = line.substr(0, line.size() - 2);
        if (scip_sum(payload) != line.back()) return fail(ScipError::bad_info_line);
      } else {
        if (line.size() < 2) return fail(ScipError::bad_data_sum);
        payload = line.substr(0, line.size() - 1);
        if (scip_sum(payload) != line.back()) return fail(ScipError::bad_data_sum);
      }
      const bool timestamp_line = is_scan_reply() && data_lines_ == 0;
      ++data_lines_;
      if (timestamp_line) {
        if (payload.size() != 4 || !scip_decode(payload, reply_.timestamp_ms)) return fail(ScipError::bad_timestamp);
        reply_.has_timestamp = true;
        return ScipEvent::none;
      }
      if (is_info_reply()) {
        if (reply_.line_count >= kScipMaxInfoLines) return fail(ScipError::too_much_data);
        reply_.line_offset[reply_.line_count] = reply_.data_len;
        reply_.line_len[reply_.line_count] = static_cast<std::uint8_t>(payload.size());
        ++reply_.line_count;
      } else {
        if (last_data_line_short_) return fail(ScipError::short_data_line);
        if (payload.size() > kScipCharsPerLine) return fail(ScipError::line_too_long);
        last_data_line_short_ = payload.size() < kScipCharsPerLine;
      }
      if (reply_.data_len + payload.size() > kScipMaxData) return fail(ScipError::too_much_data);
      for (const char c : payload) reply_.data[reply_.data_len++] = c;
      return ScipEvent::none;
    }
  }
  return ScipEvent::none;
}

std::size_t scip_encode_command(std::string_view body, char* out, std::size_t capacity) noexcept {
  if (body.size() + 1 > capacity) return 0;
  for (std::size_t i = 0; i < body.size(); ++i) out[i] = body[i];
  out[body.size()] = '\n';
  return body.size() + 1;
}

std::size_t scip_encode_md(bool two_char, int start, int end, int cluster, int interval, int scans, char* out,
                           std::size_t capacity) noexcept {
  if (start < 0 || start > 9999 || end < start || end > 9999 || cluster < 0 || cluster > 99 || interval < 0 ||
      interval > 9 || scans < 0 || scans > 99) {
    return 0;
  }
  char body[32];
  const int n = std::snprintf(body, sizeof body, "%s%04d%04d%02d%01d%02d", two_char ? "MS" : "MD", start, end,
                              cluster, interval, scans);
  if (n <= 0) return 0;
  return scip_encode_command(std::string_view(body, static_cast<std::size_t>(n)), out, capacity);
}

}  // namespace drivers::urg
