#include "drivers/mavlink/mavlink_codec.hpp"

#include <cstring>

#include "drivers/mavlink/sha256.hpp"
#include "hal/kit/crc16.hpp"

namespace drivers::mavlink {

std::uint16_t crc_x25(const std::uint8_t* data, std::size_t n, std::uint16_t crc) noexcept {
  for (std::size_t i = 0; i < n; ++i) crc = hal::kit::crc16_ccitt_reflected_update(crc, data[i]);
  return crc;
}

const MessageInfo* find_message(std::span<const MessageInfo> table, std::uint32_t id) noexcept {
  std::size_t lo = 0, hi = table.size();
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (table[mid].id < id) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo < table.size() && table[lo].id == id ? &table[lo] : nullptr;
}

std::uint64_t signing_timestamp_from_unix_ns(std::int64_t unix_ns) noexcept {
  const std::int64_t since = unix_ns - kSigningEpochUnixS * 1000000000LL;
  if (since <= 0) return 0;
  return (static_cast<std::uint64_t>(since) / 10000u) & kTimestampMask;
}

Signature compute_signature(const SigningKey& key, const std::uint8_t* frame, std::size_t n) noexcept {
  Sha256 h;
  h.update(key.data(), key.size());
  h.update(frame, n);
  const Sha256::Digest d = h.finish();
  Signature s{};
  std::memcpy(s.data(), d.data(), s.size());
  return s;
}

std::size_t encode_frame(const FrameHeader& h, std::uint32_t msgid, std::uint8_t crc_extra, const std::uint8_t* payload,
                         std::size_t len, std::uint8_t* out, std::size_t cap, Signer* signer) noexcept {
  if (len > kMaxPayload || msgid > 0xFFFFFFu) return 0;
  while (len > 1 && payload[len - 1] == 0) --len;  // zero-trimming: the receiver extends with zeros
  const std::size_t total = frame_capacity(len, signer != nullptr);
  if (cap < total) return 0;
  out[0] = kStxV2;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = signer != nullptr ? kIncompatSigned : 0;
  out[3] = h.compat_flags;
  out[4] = h.seq;
  out[5] = h.system_id;
  out[6] = h.component_id;
  out[7] = static_cast<std::uint8_t>(msgid & 0xFFu);
  out[8] = static_cast<std::uint8_t>((msgid >> 8) & 0xFFu);
  out[9] = static_cast<std::uint8_t>((msgid >> 16) & 0xFFu);
  if (len > 0) std::memcpy(out + kHeaderV2, payload, len);
  std::uint16_t crc = crc_x25(out + 1, kHeaderV2 - 1 + len);
  crc = hal::kit::crc16_ccitt_reflected_update(crc, crc_extra);
  std::size_t n = kHeaderV2 + len;
  out[n++] = static_cast<std::uint8_t>(crc & 0xFFu);
  out[n++] = static_cast<std::uint8_t>(crc >> 8);
  if (signer != nullptr) {
    const std::uint64_t ts = signer->timestamp & kTimestampMask;
    out[n++] = signer->link_id;
    for (int i = 0; i < 6; ++i) out[n++] = static_cast<std::uint8_t>(ts >> (8 * i));
    const Signature s = compute_signature(signer->key, out, n);
    std::memcpy(out + n, s.data(), s.size());
    n += s.size();
    signer->timestamp = ts + 1;
  }
  return n;
}

const char* to_string(MavlinkError e) noexcept {
  switch (e) {
    case MavlinkError::none: return "none";
    case MavlinkError::garbage: return "garbage";
    case MavlinkError::unknown_incompat_flags: return "unknown incompat flags";
    case MavlinkError::unknown_message: return "unknown message";
    case MavlinkError::bad_length: return "bad length";
    case MavlinkError::bad_crc: return "bad crc";
    case MavlinkError::truncated: return "truncated";
    case MavlinkError::bad_signature: return "bad signature";
    case MavlinkError::stale_timestamp: return "stale timestamp";
    case MavlinkError::replayed_timestamp: return "replayed timestamp";
    case MavlinkError::stream_table_full: return "stream table full";
    case MavlinkError::count: break;
  }
  return "?";
}

const char* to_string(Auth a) noexcept {
  switch (a) {
    case Auth::not_signed: return "unsigned";
    case Auth::verified: return "verified";
    case Auth::not_checked: return "not checked";
    case Auth::bad_signature: return "bad signature";
    case Auth::stale_timestamp: return "stale timestamp";
    case Auth::replayed_timestamp: return "replayed timestamp";
    case Auth::stream_table_full: return "stream table full";
  }
  return "?";
}

// --- decoder -------------------------------------------------------------------

void MavlinkDecoder::reset() noexcept {
  window_.clear();
  state_ = State::stx;
}

void MavlinkDecoder::reset_streams() noexcept { streams_ = {}; }

MavlinkEvent MavlinkDecoder::feed(std::uint8_t byte) noexcept {
  if (window_.push(byte)) state_ = State::stx;  // unreachable: the window holds two frames
  return next();
}

MavlinkEvent MavlinkDecoder::next() noexcept {
  while (window_.unscanned()) {
    window_.take();  // the state machine reads the candidate whole
    const MavlinkEvent e = step();
    if (e != MavlinkEvent::none) return e;
  }
  return MavlinkEvent::none;
}

MavlinkEvent MavlinkDecoder::flush() noexcept {
  const MavlinkEvent e = next();
  if (e != MavlinkEvent::none) return e;
  if (window_.candidate_size() > 0) return fail(MavlinkError::truncated);  // a frame in progress, and no more bytes
  return MavlinkEvent::none;
}

MavlinkEvent MavlinkDecoder::fail(MavlinkError e) noexcept {
  last_error_ = e;
  ++errors_[static_cast<std::size_t>(e)];
  // The bad frame's STX is used up; everything after it is decoded again.
  window_.reject();
  state_ = State::stx;
  return MavlinkEvent::error;
}

MavlinkEvent MavlinkDecoder::not_a_start() noexcept {
  state_ = State::stx;
  if (!window_.skip()) return MavlinkEvent::none;
  last_error_ = MavlinkError::garbage;  // one error per run of garbage
  ++errors_[static_cast<std::size_t>(MavlinkError::garbage)];
  return MavlinkEvent::error;
}

MavlinkEvent MavlinkDecoder::step() noexcept {
  const std::size_t have = window_.candidate_size();
  const std::uint8_t* f = window_.candidate();
  switch (state_) {
    case State::stx:
      if (f[0] != kStxV2 && f[0] != kStxV1) return not_a_start();
      state_ = State::header;
      return MavlinkEvent::none;
    case State::header:
      if (have < (f[0] == kStxV2 ? kHeaderV2 : kHeaderV1)) return MavlinkEvent::none;
      return check_header();
    case State::body:
      if (have < need_) return MavlinkEvent::none;
      return complete();
  }
  return MavlinkEvent::none;
}

MavlinkEvent MavlinkDecoder::check_header() noexcept {
  const std::uint8_t* f = window_.candidate();
  const bool v2 = f[0] == kStxV2;
  const std::uint8_t len = f[1];
  bool is_signed = false;
  std::uint32_t msgid = 0;
  if (v2) {
    if ((f[2] & ~kKnownIncompatFlags) != 0) return fail(MavlinkError::unknown_incompat_flags);
    is_signed = (f[2] & kIncompatSigned) != 0;
    msgid = static_cast<std::uint32_t>(f[7]) | (static_cast<std::uint32_t>(f[8]) << 8) |
            (static_cast<std::uint32_t>(f[9]) << 16);
  } else {
    msgid = f[5];
  }
  info_ = find_message(messages_, msgid);
  if (info_ == nullptr) return fail(MavlinkError::unknown_message);
  // v2 may trim an all-zero tail; v1 carries the fields without extensions
  // (a sender may add them: not more than the message has).
  if (len > info_->max_length || (!v2 && len < info_->min_length)) return fail(MavlinkError::bad_length);
  need_ = static_cast<std::uint16_t>((v2 ? kHeaderV2 : kHeaderV1) + len + kCrcSize +
                                     (is_signed ? kSignatureBlockSize : 0));
  state_ = State::body;
  return MavlinkEvent::none;
}

MavlinkEvent MavlinkDecoder::complete() noexcept {
  const std::uint8_t* f = window_.candidate();
  const bool v2 = f[0] == kStxV2;
  const std::size_t header = v2 ? kHeaderV2 : kHeaderV1;
  const std::uint8_t len = f[1];
  std::uint16_t crc = crc_x25(f + 1, header - 1 + len);
  crc = hal::kit::crc16_ccitt_reflected_update(crc, info_->crc_extra);
  const std::uint16_t rx = static_cast<std::uint16_t>(f[header + len] | (f[header + len + 1] << 8));
  if (crc != rx) return fail(MavlinkError::bad_crc);

  frame_.version = v2 ? 2 : 1;
  frame_.length = len;
  if (v2) {
    frame_.incompat_flags = f[2];
    frame_.compat_flags = f[3];
    frame_.seq = f[4];
    frame_.system_id = f[5];
    frame_.component_id = f[6];
    frame_.msgid = info_->id;
  } else {
    frame_.incompat_flags = 0;
    frame_.compat_flags = 0;
    frame_.seq = f[2];
    frame_.system_id = f[3];
    frame_.component_id = f[4];
    frame_.msgid = info_->id;
  }
  std::memcpy(frame_.payload.data(), f + header, len);
  std::memset(frame_.payload.data() + len, 0, frame_.payload.size() - len);  // zero-extension
  frame_.is_signed = v2 && (f[2] & kIncompatSigned) != 0;
  frame_.link_id = 0;
  frame_.timestamp = 0;
  frame_.signature = {};
  if (frame_.is_signed) {
    const std::uint8_t* s = f + header + len + kCrcSize;
    frame_.link_id = s[0];
    for (int i = 0; i < 6; ++i) frame_.timestamp |= static_cast<std::uint64_t>(s[1 + i]) << (8 * i);
    std::memcpy(frame_.signature.data(), s + 7, frame_.signature.size());
  }
  frame_.auth = authenticate();

  window_.accept();  // the frame's bytes are used up
  state_ = State::stx;
  MavlinkError reason = MavlinkError::none;
  switch (frame_.auth) {
    case Auth::not_signed:
    case Auth::verified:
    case Auth::not_checked:
      ++frames_;
      return MavlinkEvent::frame;
    case Auth::bad_signature: reason = MavlinkError::bad_signature; break;
    case Auth::stale_timestamp: reason = MavlinkError::stale_timestamp; break;
    case Auth::replayed_timestamp: reason = MavlinkError::replayed_timestamp; break;
    case Auth::stream_table_full: reason = MavlinkError::stream_table_full; break;
  }
  last_error_ = reason;
  ++errors_[static_cast<std::size_t>(reason)];
  ++rejected_;
  return MavlinkEvent::rejected;
}

Auth MavlinkDecoder::authenticate() noexcept {
  if (!frame_.is_signed) return Auth::not_signed;
  if (!have_key_) return Auth::not_checked;
  const std::uint8_t* f = window_.candidate();
  const std::size_t signed_bytes = kHeaderV2 + frame_.length + kCrcSize + 7;
  if (compute_signature(key_, f, signed_bytes) != frame_.signature) return Auth::bad_signature;
  Stream* slot = nullptr;
  Stream* free_slot = nullptr;
  for (Stream& s : streams_) {
    if (s.used && s.system_id == frame_.system_id && s.component_id == frame_.component_id &&
        s.link_id == frame_.link_id) {
      slot = &s;
      break;
    }
    if (!s.used && free_slot == nullptr) free_slot = &s;
  }
  if (slot != nullptr) {
    if (frame_.timestamp <= slot->timestamp) return Auth::replayed_timestamp;
  } else {
    if (frame_.timestamp + kStaleWindow < local_time_) return Auth::stale_timestamp;
    if (free_slot == nullptr) return Auth::stream_table_full;
    slot = free_slot;
    slot->used = true;
    slot->system_id = frame_.system_id;
    slot->component_id = frame_.component_id;
    slot->link_id = frame_.link_id;
  }
  slot->timestamp = frame_.timestamp;
  if (frame_.timestamp > local_time_) local_time_ = frame_.timestamp;
  return Auth::verified;
}

}  // namespace drivers::mavlink
