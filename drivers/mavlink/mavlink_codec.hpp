#pragma once
// MAVLink framing as a pure codec: v2 frames (0xFD) to and from bytes, v1
// frames (0xFE) from bytes, the X.25 CRC with each message's CRC_EXTRA,
// payload zero-trimming on send and zero-extension on receive, the
// incompatibility flags, and message signing (SHA-256, 48-bit signature,
// timestamps in 10 us units since 2015-01-01, link id, a replay window per
// (system, component, link) stream). No I/O, no heap, never throws. Errors
// follow the codecs' idiom of hal/kit/result.hpp: a kind (MavlinkError)
// counted by kind, the house Error made from it only when asked.
// The typed messages are in mavlink_messages.hpp.
//
// Wire facts (mavlink.io, "Serialization" and "Message signing"):
//   v2: FD len incompat compat seq sysid compid msgid(3, LE) payload crc(2, LE) [signature(13)]
//   v1: FE len seq sysid compid msgid(1) payload crc(2)
//   crc: X.25 (CRC-16/MCRF4XX) over every byte after STX up to the payload's
//        end, then the message's CRC_EXTRA byte.
//   signature block: link id, timestamp (6 bytes LE), the first 6 bytes of
//        SHA-256(key(32) + header(10, with STX) + payload + crc + link id + timestamp).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/kit/result.hpp"
#include "hal/kit/resync_window.hpp"

namespace drivers::mavlink {

inline constexpr std::uint8_t kStxV1 = 0xFE;
inline constexpr std::uint8_t kStxV2 = 0xFD;
inline constexpr std::size_t kHeaderV1 = 6;   // with STX
inline constexpr std::size_t kHeaderV2 = 10;  // with STX
inline constexpr std::size_t kCrcSize = 2;
inline constexpr std::size_t kSignatureBlockSize = 13;  // link id, timestamp(6), signature(6)
inline constexpr std::size_t kMaxPayload = 255;
inline constexpr std::size_t kMaxFrameBytes = kHeaderV2 + kMaxPayload + kCrcSize + kSignatureBlockSize;  // 280
inline constexpr std::uint8_t kIncompatSigned = 0x01;
inline constexpr std::uint8_t kKnownIncompatFlags = kIncompatSigned;  // any other bit: the frame is refused

// X.25 CRC (CRC-16/MCRF4XX: poly 0x1021 reflected, seed 0xFFFF; check("123456789") = 0x6F91).
inline constexpr std::uint16_t kCrcSeed = 0xFFFF;
std::uint16_t crc_x25(const std::uint8_t* data, std::size_t n, std::uint16_t crc = kCrcSeed) noexcept;

// What the framing needs to know of a message.
struct MessageInfo {
  std::uint32_t id = 0;
  std::uint8_t crc_extra = 0;
  std::uint8_t min_length = 0;  // the fields without extensions (a v1 payload)
  std::uint8_t max_length = 0;  // with every extension field
  const char* name = "";
};
// The messages of mavlink_messages.hpp, sorted by id.
std::span<const MessageInfo> known_messages() noexcept;
// The entry for an id in a table sorted by id, or nullptr.
const MessageInfo* find_message(std::span<const MessageInfo> table, std::uint32_t id) noexcept;

// --- signing ---------------------------------------------------------------------
using SigningKey = std::array<std::uint8_t, 32>;
using Signature = std::array<std::uint8_t, 6>;
inline constexpr std::int64_t kSigningEpochUnixS = 1420070400;      // 2015-01-01T00:00:00Z
inline constexpr std::uint64_t kTimestampMask = (1ull << 48) - 1;   // 48 bits on the wire
inline constexpr std::uint64_t kTimestampUnitsPerS = 100000;        // 10 us
// The signing timestamp (10 us units since 2015-01-01) of a Unix time in ns; 0 before the epoch.
std::uint64_t signing_timestamp_from_unix_ns(std::int64_t unix_ns) noexcept;
// The signature of a signed v2 frame: `frame` holds its bytes from STX up to
// and including the timestamp (kHeaderV2 + len + kCrcSize + 7 bytes).
Signature compute_signature(const SigningKey& key, const std::uint8_t* frame, std::size_t n) noexcept;

// --- encoding (v2 only) ----------------------------------------------------------
struct FrameHeader {
  std::uint8_t seq = 0;
  std::uint8_t system_id = 0;
  std::uint8_t component_id = 0;
  std::uint8_t compat_flags = 0;
};

// What signs the frames of one link. The timestamp of each frame is the
// larger of `timestamp` and the previous frame's plus one, so it strictly
// increases even when frames go out faster than 10 us apart; advance it
// from the clock with advance_to().
struct Signer {
  SigningKey key{};
  std::uint8_t link_id = 0;
  std::uint64_t timestamp = 0;  // the next frame's, 10 us units since 2015-01-01
  void advance_to(std::uint64_t now) noexcept {
    if (now > timestamp) timestamp = now;
  }
};

// The bytes a v2 frame of `len` payload bytes needs at most.
constexpr std::size_t frame_capacity(std::size_t len, bool is_signed) noexcept {
  return kHeaderV2 + len + kCrcSize + (is_signed ? kSignatureBlockSize : 0);
}
// A v2 frame around a payload: trailing zero bytes are trimmed (at least one
// byte stays), the CRC is the message's, and with a signer the frame is
// signed (and the signer's timestamp advanced). Returns the frame's size, or
// 0 when `len` exceeds kMaxPayload, msgid 24 bits, or `cap` the frame.
std::size_t encode_frame(const FrameHeader& h, std::uint32_t msgid, std::uint8_t crc_extra, const std::uint8_t* payload,
                         std::size_t len, std::uint8_t* out, std::size_t cap, Signer* signer = nullptr) noexcept;

// --- decoding --------------------------------------------------------------------
enum class MavlinkError : std::uint8_t {
  none = 0,
  garbage,            // bytes outside any frame (counted once per run of bytes)
  unknown_incompat_flags,  // a v2 incompatibility flag this codec does not know
  unknown_message,     // no CRC_EXTRA for its id: it cannot be checked (see MavlinkDecoder)
  bad_length,          // longer than its message (v1: not between its min and max length)
  bad_crc,             // also what a frame cut short in a stream turns into
  truncated,          // the input ended inside a frame (flush())
  bad_signature,       // signed, a key is set, the signature is not the key's
  stale_timestamp,     // a new stream's timestamp more than a minute behind the local time
  replayed_timestamp,  // not newer than the stream's last accepted timestamp
  stream_table_full,    // a new (system, component, link) stream and no slot left for it
  count
};
inline constexpr std::size_t kMavlinkErrorCount = static_cast<std::size_t>(MavlinkError::count);
const char* to_string(MavlinkError e) noexcept;

// What became of a frame's signature.
enum class Auth : std::uint8_t {
  not_signed,      // no signature (every v1 frame)
  verified,      // signed with the decoder's key, timestamp fresh for its stream
  not_checked,    // signed, but the decoder has no key
  bad_signature,  // the rest: the frame is rejected (MavlinkEvent::rejected)
  stale_timestamp,
  replayed_timestamp,
  stream_table_full,
};
const char* to_string(Auth a) noexcept;

struct Frame {
  std::uint8_t version = 2;  // 1 or 2
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t system_id = 0;
  std::uint8_t component_id = 0;
  std::uint32_t msgid = 0;
  std::uint8_t length = 0;  // payload bytes on the wire (after trimming)
  // The payload, zero past `length` (a trimmed payload and absent extension
  // fields read as zero): always readable up to the message's max length.
  std::array<std::uint8_t, kMaxPayload> payload{};
  bool is_signed = false;
  std::uint8_t link_id = 0;      // valid when signed
  std::uint64_t timestamp = 0;   // valid when signed
  Signature signature{};         // valid when signed
  Auth auth = Auth::not_signed;
};

enum class MavlinkEvent : std::uint8_t {
  none,
  frame,     // frame() is a frame to use
  rejected,  // frame() is a whole frame (CRC good) whose signature failed: last_error() says why; do not trust it
  error,     // bytes that are no frame: last_error() says why
};

// Frames from a byte stream, one byte at a time. Each frame is checked
// against a table of messages (known_messages() unless another is given):
// the CRC cannot be checked without the message's CRC_EXTRA, so a frame of an
// unknown id is not passed through but counted (kUnknownMessage) and its
// bytes decoded again like any bad frame's.
//
// A frame that turns out bad (unknown incompatibility flag, unknown message,
// impossible length, wrong CRC, cut short) may have taken the start of the
// next frame, or whole frames, as its payload: the decoder keeps the bytes
// of the frame in progress and re-scans them from the byte after its STX, so
// nothing that followed the bad frame is lost. The bad frame counts as one
// error; its other bytes count as garbage bytes, not as another error. One
// byte can then complete several events: after feed(), call next() until it
// returns kNone. A datagram transport calls flush() at the end of each
// datagram (until kNone): a frame still in progress is then cut (kTruncated).
//
// Signing: with a key set, a signed frame is verified; a wrong signature, a
// timestamp not newer than its stream's last (replay) or, for a stream not
// yet seen, more than a minute behind the local time (stale) rejects it
// (kRejected, counted by reason). Only verified frames advance a stream's
// window and the local time (the newest of set_time() and every verified
// timestamp). Unsigned frames pass with Auth::not_signed: which messages must
// be signed is the caller's policy.
class MavlinkDecoder {
 public:
  static constexpr std::size_t kMaxStreams = 16;
  static constexpr std::uint64_t kStaleWindow = 60 * kTimestampUnitsPerS;  // one minute

  MavlinkDecoder() noexcept : MavlinkDecoder(known_messages()) {}
  explicit MavlinkDecoder(std::span<const MessageInfo> messages) noexcept : messages_(messages) {}

  void set_signing_key(const SigningKey& key) noexcept {
    key_ = key;
    have_key_ = true;
  }
  void clear_signing_key() noexcept { have_key_ = false; }
  // The local time in signing units (never goes back: the larger value stays).
  void set_time(std::uint64_t timestamp) noexcept {
    if (timestamp > local_time_) local_time_ = timestamp;
  }
  std::uint64_t local_time() const noexcept { return local_time_; }
  // Forgets every stream's window (a new key, say).
  void reset_streams() noexcept;

  // Takes one byte; returns the first event it completes, or kNone.
  MavlinkEvent feed(std::uint8_t byte) noexcept;
  // The next event from bytes already fed, or kNone when there is none.
  MavlinkEvent next() noexcept;
  // As next(), but the input has ended: a frame in progress is cut.
  MavlinkEvent flush() noexcept;
  std::size_t pending() const noexcept { return window_.pending(); }
  // Valid after kFrame or kRejected until the next feed(), next() or flush().
  const Frame& frame() const noexcept { return frame_; }
  MavlinkError last_error() const noexcept { return last_error_; }
  // The last error (or rejection) as the house Error ("mavlink: <kind>"), made on demand.
  hal::kit::Error error() const noexcept { return hal::kit::codec_error(last_error_, "mavlink"); }
  // Forgets the frame in progress and every byte not yet decoded (not the streams).
  void reset() noexcept;

  std::uint64_t frames() const noexcept { return frames_; }
  std::uint64_t rejected() const noexcept { return rejected_; }
  std::uint64_t errors(MavlinkError e) const noexcept { return errors_[static_cast<std::size_t>(e)]; }
  const std::array<std::uint64_t, kMavlinkErrorCount>& error_counts() const noexcept { return errors_; }
  std::uint64_t garbage_bytes() const noexcept { return window_.garbage_bytes(); }

 private:
  enum class State : std::uint8_t { stx, header, body };
  struct Stream {
    bool used = false;
    std::uint8_t system_id = 0, component_id = 0, link_id = 0;
    std::uint64_t timestamp = 0;
  };
  MavlinkEvent step() noexcept;
  MavlinkEvent check_header() noexcept;
  MavlinkEvent complete() noexcept;
  Auth authenticate() noexcept;
  MavlinkEvent fail(MavlinkError e) noexcept;
  MavlinkEvent not_a_start() noexcept;

  std::span<const MessageInfo> messages_;
  const MessageInfo* info_ = nullptr;
  // The frame in progress (from its STX) and the bytes fed but not yet decoded (hal/kit/resync_window.hpp).
  hal::kit::ResyncWindow<2 * kMaxFrameBytes> window_;
  std::uint16_t need_ = 0;  // bytes of the frame in progress, once its header is in
  State state_ = State::stx;
  Frame frame_;
  SigningKey key_{};
  bool have_key_ = false;
  std::uint64_t local_time_ = 0;
  std::array<Stream, kMaxStreams> streams_{};
  MavlinkError last_error_ = MavlinkError::none;
  std::uint64_t frames_ = 0;
  std::uint64_t rejected_ = 0;
  std::array<std::uint64_t, kMavlinkErrorCount> errors_{};
};

}  // namespace drivers::mavlink
