#pragma once
// The estimator log: every input that reaches the fusion, every step, and
// every estimate it published, in the order they happened. Replaying a log
// through a FusionCore built with the same configuration reproduces the
// estimates bit for bit (replay_log() checks it record by record).
//
// Format (little-endian, independent of the host's struct layout, so an
// Atom's log replays on a workstation):
//   file:    "MAVELOG2", then records (format 2: the laser odometer's and the
//            mirrors' outputs instead of format 1's whole scans; a format 1
//            log is refused by its header)
//   record:  u8 kind | u16 payload length | payload | u16 Fletcher-16 of the payload
// Payload fields are written one by one (i64, f64 as its IEEE bits, f32,
// u16, u8); docs/datasets.md lists each kind's fields.
//
// The loop appends records into fixed blocks (no allocation) and hands full
// blocks to a writer thread through an SPSC ring; a full ring drops the
// block and counts it, it never blocks the loop.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "estimation/fusion/fusion_core.hpp"

namespace estimation::loop {

using fusion::TimeNs;

inline constexpr char kLogMagic[8] = {'M', 'A', 'V', 'E', 'L', 'O', 'G', '2'};

enum class RecordKind : std::uint8_t {
  initialise = 1,
  attitude = 2,
  imu = 3,
  baro = 4,
  rangefinder = 5,
  // 6: a whole scan, format 1 only (retired)
  ground_camera = 7,
  tracker = 8,
  step = 9,
  estimate = 10,
  laser = 11,          // the laser worker's increment (OdometryInput, same fields as ground_camera)
  mirror_height = 12,  // the laser worker's mirror height (same fields as baro)
};

struct InitialiseRecord {
  TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};
struct StepRecord {
  TimeNs now = 0;
};
// What an estimate is checked on in a replay (the published pose and its flags).
struct EstimateRecord {
  TimeNs t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  std::uint32_t reset_count = 0;
  bool position_valid = false;
  bool height_valid = false;
  static EstimateRecord of(const fusion::FusedEstimate& e);
  bool operator==(const EstimateRecord&) const = default;
};
struct BaroRecord {
  fusion::HeightInput in;
};
struct RangefinderRecord {
  fusion::HeightInput in;
};
struct LaserRecord {
  fusion::OdometryInput in;
};
struct MirrorHeightRecord {
  fusion::HeightInput in;
};

using Record = std::variant<InitialiseRecord, fusion::AttitudeInput, fusion::ImuInput, BaroRecord, RangefinderRecord,
                            LaserRecord, fusion::OdometryInput, fusion::TrackerInput, StepRecord, EstimateRecord,
                            MirrorHeightRecord>;

// An odometry record's payload (t, t_prev, flags, detail, dx dy dyaw, covariance).
inline constexpr std::size_t kOdometryBytes = 8 + 8 + 2 + 24 + 72;
// The largest encoded record (an odometry increment) plus its framing.
inline constexpr std::size_t kMaxRecordBytes = 5 + kOdometryBytes;

// Encodes one record into out (at least kMaxRecordBytes); returns the bytes written.
std::size_t encode(const Record& r, std::span<std::uint8_t> out);

enum class DecodeError : std::uint8_t {
  none = 0,
  truncated,      // the record runs past the end of the data (a log cut short)
  unknown_kind,
  bad_length,     // the payload length does not fit the kind
  bad_checksum,
  bad_value,      // a field out of range (a flag byte)
  count
};
// The codecs' idiom of hal/kit/result.hpp: the kind indexes LogReader's
// counters; hal::kit::codec_error(e, "estimator log") is the house Error.
const char* to_string(DecodeError e);
inline constexpr int kDecodeErrors = static_cast<int>(DecodeError::count);

// Reads records out of a byte buffer. After an error the reader skips one
// byte and looks for the next record that checks out, counting what it
// skipped, so one damaged record loses only itself.
class LogReader {
 public:
  explicit LogReader(std::span<const std::uint8_t> data);
  bool has_magic() const noexcept { return magic_ok_; }
  // The next good record; false at the end of the data.
  bool next(Record& out);
  // Decodes one record at the start of `data`; `used` is its size.
  static DecodeError decode(std::span<const std::uint8_t> data, Record& out, std::size_t& used);

  std::uint64_t records() const noexcept { return records_; }
  std::uint64_t errors(DecodeError e) const noexcept { return errors_[static_cast<std::size_t>(e)]; }
  std::uint64_t skipped_bytes() const noexcept { return skipped_; }

 private:
  std::span<const std::uint8_t> data_;
  std::size_t pos_ = 0;
  bool magic_ok_ = false;
  std::uint64_t records_ = 0, skipped_ = 0;
  std::array<std::uint64_t, kDecodeErrors> errors_{};
};

// A block of encoded records, the unit the loop hands to the writer.
struct LogBlock {
  static constexpr std::size_t kCapacity = 16384;
  std::uint32_t size = 0;
  std::array<std::uint8_t, kCapacity> bytes{};
};

// Replays a log through `core` (fresh, built with the flight's configuration):
// feeds each input, steps at each step record, and compares every estimate
// with the logged one.
struct ReplayResult {
  std::uint64_t inputs = 0, steps = 0, estimates_checked = 0, mismatches = 0;
  std::int64_t first_mismatch_step = -1;
  std::vector<fusion::FusedEstimate> estimates;  // what the replay published, one per step
  bool reproduced() const noexcept { return estimates_checked > 0 && mismatches == 0; }
};
ReplayResult replay_log(std::span<const std::uint8_t> log, fusion::FusionCore& core, bool keep_estimates = false);

// Reads a whole log file; empty and an error message on failure.
std::vector<std::uint8_t> read_log_file(const std::string& path, std::string& error);

}  // namespace estimation::loop
