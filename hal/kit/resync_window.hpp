#pragma once
// The bytes a stream decoder keeps while it looks for its next frame, and
// the rule by which it finds frames again after garbage or a bad frame.
//
// A frame that turns out bad (cut short, an impossible length, a wrong
// checksum) may have taken the start of the next frame, or whole frames, as
// its payload. So the decoder keeps every byte of the frame in progress (the
// candidate) and, when it rejects one, scans its bytes again from the one
// after its start: nothing that followed a bad frame is lost. The AscTec LL
// and MAVLink decoders are written on it (drivers/asctec, drivers/mavlink);
// each keeps its own state machine and error counts, this holds the buffer
// and the garbage bookkeeping they share:
//
//   [head, scan)  the candidate: the bytes of the frame in progress so far
//   [scan, end)   bytes fed but not yet scanned (after a re-scan, or while
//                 the caller has events waiting)
//
// Every event uses up at least one byte, so what is kept never exceeds a
// frame plus the byte being pushed; the buffer holds two frames, so that the
// kept bytes are moved to the front at most once a frame. Allocation-free,
// no exceptions.
//
// Garbage: a byte that starts no frame, and the remaining bytes of a
// rejected one, are garbage bytes. A run of them is one error, not one per
// byte: skip() says when a run begins (report it then), reject() counts the
// rejected frame's start as the run's first byte (its error already told).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace hal::kit {

template <std::size_t Capacity>
class ResyncWindow {
  static_assert(Capacity >= 2 && Capacity <= 65535, "indices are 16-bit");

 public:
  // Appends a byte. Returns true if the window was full of one candidate and
  // its first byte had to become garbage (the decoder restarts its state
  // machine then); that cannot happen while the capacity holds two frames.
  bool push(std::uint8_t byte) noexcept {
    bool dropped = false;
    if (head_ == end_) head_ = scan_ = end_ = 0;  // nothing kept: start at the front
    if (end_ == Capacity) {
      if (head_ == 0) {
        ++garbage_bytes_;
        head_ = 1;
        scan_ = head_;
        dropped = true;
      }
      const std::size_t kept = end_ - head_;
      std::memmove(buf_.data(), buf_.data() + head_, kept);
      scan_ = static_cast<std::uint16_t>(scan_ - head_);
      end_ = static_cast<std::uint16_t>(kept);
      head_ = 0;
    }
    buf_[end_++] = byte;
    return dropped;
  }

  bool unscanned() const noexcept { return scan_ < end_; }
  // Bytes fed but not yet scanned.
  std::size_t pending() const noexcept { return end_ - scan_; }
  // Moves the next unscanned byte into the candidate and returns it.
  std::uint8_t take() noexcept { return buf_[scan_++]; }
  // The candidate: its first byte, and how many of its bytes are in.
  const std::uint8_t* candidate() const noexcept { return buf_.data() + head_; }
  std::size_t candidate_size() const noexcept { return static_cast<std::size_t>(scan_ - head_); }

  // The candidate is a whole frame: its bytes are used up.
  void accept() noexcept {
    head_ = scan_;
    in_garbage_ = false;
  }
  // The candidate is a bad frame (its error counted by the caller): its start
  // is garbage, its other bytes are scanned again.
  void reject() noexcept {
    drop_first();
    in_garbage_ = true;
  }
  // The candidate's first byte starts nothing: garbage, the bytes after it
  // scanned again. True if this begins a run of garbage (one error per run).
  bool skip() noexcept {
    drop_first();
    if (in_garbage_) return false;
    in_garbage_ = true;
    return true;
  }
  // Forgets the candidate and every unscanned byte.
  void clear() noexcept {
    head_ = scan_ = end_ = 0;
    in_garbage_ = false;
  }

  // Bytes that belonged to no frame (garbage and the remains of bad frames).
  std::uint64_t garbage_bytes() const noexcept { return garbage_bytes_; }

 private:
  void drop_first() noexcept {
    ++garbage_bytes_;
    ++head_;
    scan_ = head_;
  }

  std::array<std::uint8_t, Capacity> buf_{};
  std::uint16_t head_ = 0, scan_ = 0, end_ = 0;
  bool in_garbage_ = false;
  std::uint64_t garbage_bytes_ = 0;
};

}  // namespace hal::kit
