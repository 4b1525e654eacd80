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
    case MavlinkError::kNone: return "none";
    case MavlinkError::kGarbage: return "garbage";
    case MavlinkError::kUnknownIncompatFlags: return "unknown incompat flags";
    case MavlinkError::kUnknownMessage: return "unknown message";
    case MavlinkError::kBadLength: return "bad length";
    case MavlinkError::kBadCrc: return "bad crc";
    case MavlinkError::kTruncated: return "truncated";
    case MavlinkError::kBadSignature: return "bad signature";
    case MavlinkError::kStaleTimestamp: return "stale timestamp";
    case MavlinkError::kReplayedTimestamp: return "replayed timestamp";
    case MavlinkError::kStreamTableFull: return "stream table full";
    case MavlinkError::kCount: break;
  }
  return "?";
}

const char* to_string(Auth a) noexcept {
  switch (a) {
    case Auth::kUnsigned: return "unsigned";
    case Auth::kVerified: return "verified";
    case Auth::kNotChecked: return "not checked";
    case Auth::kBadSignature: return "bad signature";
    case Auth::kStaleTimestamp: return "stale timestamp";
    case Auth::kReplayedTimestamp: return "replayed timestamp";
    case Auth::kStreamTableFull: return "stream table full";
  }
  return "?";
}

// --- decoder -------------------------------------------------------------------

void MavlinkDecoder::reset() noexcept {
  window_.clear();
  state_ = State::kStx;
}

void MavlinkDecoder::reset_streams() noexcept { streams_ = {}; }

MavlinkEvent MavlinkDecoder::feed(std::uint8_t byte) noexcept {
  if (window_.push(byte)) state_ = State::kStx;  // unreachable: the window holds two frames
  return next();
}

MavlinkEvent MavlinkDecoder::next() noexcept {
  while (window_.unscanned()) {
    window_.take();  // the state machine reads the candidate whole
    const MavlinkEvent e = step();
    if (e != MavlinkEvent::kNone) return e;
  }
  return MavlinkEvent::kNone;
}

MavlinkEvent MavlinkDecoder::flush() noexcept {
  const MavlinkEvent e = next();
  if (e != MavlinkEvent::kNone) return e;
  if (window_.candidate_size() > 0) return fail(MavlinkError::kTruncated);  // a frame in progress, and no more bytes
  return MavlinkEvent::kNone;
}

MavlinkEvent MavlinkDecoder::fail(MavlinkError e) noexcept {
  last_error_ = e;
  ++errors_[static_cast<std::size_t>(e)];
  // The bad frame's STX is used up; everything after it is decoded again.
  window_.reject();
  state_ = State::kStx;
  return MavlinkEvent::kError;
}

MavlinkEvent MavlinkDecoder::not_a_start() noexcept {
  state_ = State::kStx;
  if (!window_.skip()) return MavlinkEvent::kNone;
  last_error_ = MavlinkError::kGarbage;  // one error per run of garbage
  ++errors_[static_cast<std::size_t>(MavlinkError::kGarbage)];
  return MavlinkEvent::kError;
}

MavlinkEvent MavlinkDecoder::step() noexcept {
  const std::size_t have = window_.candidate_size();
  const std::uint8_t* f = window_.candidate();
  switch (state_) {
    case State::kStx:
      if (f[0] != kStxV2 && f[0] != kStxV1) return not_a_start();
      state_ = State::kHeader;
      return MavlinkEvent::kNone;
    case State::kHeader:
      if (have < (f[0] == kStxV2 ? kHeaderV2 : kHeaderV1)) return MavlinkEvent::kNone;
      return check_header();
    case State::kBody:
      if (have < need_) return MavlinkEvent::kNone;
      return complete();
  }
  return MavlinkEvent::kNone;
}

MavlinkEvent MavlinkDecoder::check_header() noexcept {
  const std::uint8_t* f = window_.candidate();
  const bool v2 = f[0] == kStxV2;
  const std::uint8_t len = f[1];
  bool is_signed = false;
  std::uint32_t msgid = 0;
  if (v2) {
    if ((f[2] & ~kKnownIncompatFlags) != 0) return fail(MavlinkError::kUnknownIncompatFlags);
    is_signed = (f[2] & kIncompatSigned) != 0;
    msgid = static_cast<std::uint32_t>(f[7]) | (static_cast<std::uint32_t>(f[8]) << 8) |
            (static_cast<std::uint32_t>(f[9]) << 16);
  } else {
    msgid = f[5];
  }
  info_ = find_message(messages_, msgid);
  if (info_ == nullptr) return fail(MavlinkError::kUnknownMessage);
  // v2 may trim an all-zero tail; v1 carries the fields without extensions
  // (a sender may add them: not more than the message has).
  if (len > info_->max_length || (!v2 && len < info_->min_length)) return fail(MavlinkError::kBadLength);
  need_ = static_cast<std::uint16_t>((v2 ? kHeaderV2 : kHeaderV1) + len + kCrcSize +
                                     (is_signed ? kSignatureBlockSize : 0));
  state_ = State::kBody;
  return MavlinkEvent::kNone;
}

MavlinkEvent MavlinkDecoder::complete() noexcept {
  const std::uint8_t* f = window_.candidate();
  const bool v2 = f[0] == kStxV2;
  const std::size_t header = v2 ? kHeaderV2 : kHeaderV1;
  const std::uint8_t len = f[1];
  std::uint16_t crc = crc_x25(f + 1, header - 1 + len);
  crc = hal::kit::crc16_ccitt_reflected_update(crc, info_->crc_extra);
  const std::uint16_t rx = static_cast<std::uint16_t>(f[header + len] | (f[header + len + 1] << 8));
  if (crc != rx) return fail(MavlinkError::kBadCrc);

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
  state_ = State::kStx;
  MavlinkError reason = MavlinkError::kNone;
  switch (frame_.auth) {
    case Auth::kUnsigned:
    case Auth::kVerified:
    case Auth::kNotChecked:
      ++frames_;
      return MavlinkEvent::kFrame;
    case Auth::kBadSignature: reason = MavlinkError::kBadSignature; break;
    case Auth::kStaleTimestamp: reason = MavlinkError::kStaleTimestamp; break;
    case Auth::kReplayedTimestamp: reason = MavlinkError::kReplayedTimestamp; break;
    case Auth::kStreamTableFull: reason = MavlinkError::kStreamTableFull; break;
  }
  last_error_ = reason;
  ++errors_[static_cast<std::size_t>(reason)];
  ++rejected_;
  return MavlinkEvent::kRejected;
}

Auth MavlinkDecoder::authenticate() noexcept {
  if (!frame_.is_signed) return Auth::kUnsigned;
  if (!have_key_) return Auth::kNotChecked;
  const std::uint8_t* f = window_.candidate();
  const std::size_t signed_bytes = kHeaderV2 + frame_.length + kCrcSize + 7;
  if (compute_signature(key_, f, signed_bytes) != frame_.signature) return Auth::kBadSignature;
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
    if (frame_.timestamp <= slot->timestamp) return Auth::kReplayedTimestamp;
  } else {
    if (frame_.timestamp + kStaleWindow < local_time_) return Auth::kStaleTimestamp;
    if (free_slot == nullptr) return Auth::kStreamTableFull;
    slot = free_slot;
    slot->used = true;
    slot->system_id = frame_.system_id;
    slot->component_id = frame_.component_id;
    slot->link_id = frame_.link_id;
  }
  slot->timestamp = frame_.timestamp;
  if (frame_.timestamp > local_time_) local_time_ = frame_.timestamp;
  return Auth::kVerified;
}

}  // namespace drivers::mavlink
