#include "estimation/loop/estimator_log.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

namespace estimation::loop {
namespace {

class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  void u8(std::uint8_t v) { out_[n_++] = v; }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v & 0xff));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void vec3(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) f64(v(i));
  }
  std::size_t size() const noexcept { return n_; }
  std::uint8_t* at(std::size_t i) { return &out_[i]; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t n_ = 0;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t u8() { return in_[n_++]; }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (static_cast<std::uint16_t>(u8()) << 8));
  }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(u8()) << (8 * i);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8()) << (8 * i);
    return v;
  }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  double f64() { return std::bit_cast<double>(u64()); }
  float f32() { return std::bit_cast<float>(u32()); }
  Eigen::Vector3d vec3() {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v(i) = f64();
    return v;
  }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t n_ = 0;
};

std::uint16_t fletcher16(const std::uint8_t* p, std::size_t n) {
  std::uint32_t a = 0, b = 0;
  for (std::size_t i = 0; i < n; ++i) {
    a = (a + p[i]) % 255;
    b = (b + a) % 255;
  }
  return static_cast<std::uint16_t>((b << 8) | a);
}

void put_height(Writer& w, const fusion::HeightInput& h) {
  w.i64(h.t);
  w.f64(h.height);
  w.u8(h.valid ? 1 : 0);
  w.u8(h.detail);
}

// False when the valid byte is neither 0 nor 1 (a record that would not
// re-encode to its own bytes is not one this code wrote).
bool get_height(Reader& r, fusion::HeightInput& h) {
  h.t = r.i64();
  h.height = r.f64();
  const std::uint8_t valid = r.u8();
  h.valid = valid == 1;
  h.detail = r.u8();
  return valid <= 1;
}

struct PayloadWriter {
  Writer& w;
  RecordKind operator()(const InitialiseRecord& r) {
    w.i64(r.t);
    w.vec3(r.position);
    w.f64(r.yaw);
    w.vec3(r.velocity);
    return RecordKind::initialise;
  }
  RecordKind operator()(const fusion::AttitudeInput& r) {
    w.i64(r.t);
    w.f64(r.roll);
    w.f64(r.pitch);
    w.f64(r.yaw);
    return RecordKind::attitude;
  }
  RecordKind operator()(const fusion::ImuInput& r) {
    w.i64(r.t);
    w.vec3(r.gyro);
    w.vec3(r.accel);
    return RecordKind::imu;
  }
  RecordKind operator()(const BaroRecord& r) {
    put_height(w, r.in);
    return RecordKind::baro;
  }
  RecordKind operator()(const RangefinderRecord& r) {
    put_height(w, r.in);
    return RecordKind::rangefinder;
  }
  RecordKind operator()(const fusion::OdometryInput& r) {
    put_odometry(w, r);
    return RecordKind::ground_camera;
  }
  RecordKind operator()(const LaserRecord& r) {
    put_odometry(w, r.in);
    return RecordKind::laser;
  }
  RecordKind operator()(const MirrorHeightRecord& r) {
    put_height(w, r.in);
    return RecordKind::mirror_height;
  }
  static void put_odometry(Writer& w, const fusion::OdometryInput& r) {
    w.i64(r.t);
    w.i64(r.t_prev);
    w.u8(static_cast<std::uint8_t>((r.valid ? 1 : 0) | (r.restart ? 2 : 0) | (r.chain_start ? 4 : 0)));
    w.u8(r.detail);
    w.f64(r.dx);
    w.f64(r.dy);
    w.f64(r.dyaw);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) w.f64(r.covariance(i, j));
  }
  RecordKind operator()(const fusion::TrackerInput& r) {
    w.i64(r.t);
    w.vec3(r.p);
    w.f64(r.sigma);
    return RecordKind::tracker;
  }
  RecordKind operator()(const StepRecord& r) {
    w.i64(r.now);
    return RecordKind::step;
  }
  RecordKind operator()(const EstimateRecord& r) {
    w.i64(r.t);
    w.vec3(r.position);
    w.vec3(r.velocity);
    w.f64(r.yaw);
    w.u32(r.reset_count);
    w.u8(static_cast<std::uint8_t>((r.position_valid ? 1 : 0) | (r.height_valid ? 2 : 0)));
    return RecordKind::estimate;
  }
};

// Payload sizes of the fixed-size kinds (0: variable).
std::size_t fixed_size(RecordKind k) {
  switch (k) {
    case RecordKind::initialise: return 8 + 24 + 8 + 24;
    case RecordKind::attitude: return 32;
    case RecordKind::imu: return 56;
    case RecordKind::baro:
    case RecordKind::rangefinder:
    case RecordKind::mirror_height: return 18;
    case RecordKind::ground_camera:
    case RecordKind::laser: return kOdometryBytes;
    case RecordKind::tracker: return 40;
    case RecordKind::step: return 8;
    case RecordKind::estimate: return 8 + 24 + 24 + 8 + 4 + 1;
  }
  return 0;
}

// Kind 6 (a whole scan) was retired with format 2: the laser runs outside the
// fusion, whose inputs are its outputs (kinds 11 and 12).
bool known(std::uint8_t k) { return k >= 1 && k <= 12 && k != 6; }

}  // namespace

EstimateRecord EstimateRecord::of(const fusion::FusedEstimate& e) {
  EstimateRecord r;
  r.t = e.t;
  r.position = e.position;
  r.velocity = e.velocity;
  r.yaw = e.yaw;
  r.reset_count = e.reset_count;
  r.position_valid = e.position_valid;
  r.height_valid = e.height_valid;
  return r;
}

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::none: return "none";
    case DecodeError::truncated: return "truncated";
    case DecodeError::unknown_kind: return "unknown_kind";
    case DecodeError::bad_length: return "bad_length";
    case DecodeError::bad_checksum: return "bad_checksum";
    case DecodeError::bad_value: return "bad_value";
    case DecodeError::count: break;
  }
  return "?";
}

std::size_t encode(const Record& r, std::span<std::uint8_t> out) {
  Writer w(out);
  w.u8(0);   // kind, patched below
  w.u16(0);  // length, patched below
  const RecordKind kind = std::visit(PayloadWriter{w}, r);
  const std::size_t payload = w.size() - 3;
  *w.at(0) = static_cast<std::uint8_t>(kind);
  *w.at(1) = static_cast<std::uint8_t>(payload & 0xff);
  *w.at(2) = static_cast<std::uint8_t>(payload >> 8);
  w.u16(fletcher16(w.at(3), payload));
  return w.size();
}

DecodeError LogReader::decode(std::span<const std::uint8_t> data, Record& out, std::size_t& used) {
  used = 0;
  if (data.size() < 3) return DecodeError::truncated;
  const std::uint8_t k = data[0];
  if (!known(k)) return DecodeError::unknown_kind;
  const RecordKind kind = static_cast<RecordKind>(k);
  const std::size_t len = static_cast<std::size_t>(data[1]) | (static_cast<std::size_t>(data[2]) << 8);
  const std::size_t fixed = fixed_size(kind);
  if (fixed != 0 && len != fixed) return DecodeError::bad_length;
  if (data.size() < 3 + len + 2) return DecodeError::truncated;
  const std::span<const std::uint8_t> payload = data.subspan(3, len);
  const std::uint16_t sum =
      static_cast<std::uint16_t>(data[3 + len] | (static_cast<std::uint16_t>(data[3 + len + 1]) << 8));
  if (sum != fletcher16(payload.data(), len)) return DecodeError::bad_checksum;
  Reader r(payload);
  switch (kind) {
    case RecordKind::initialise: {
      InitialiseRecord v;
      v.t = r.i64();
      v.position = r.vec3();
      v.yaw = r.f64();
      v.velocity = r.vec3();
      out = v;
      break;
    }
    case RecordKind::attitude: {
      fusion::AttitudeInput v;
      v.t = r.i64();
      v.roll = r.f64();
      v.pitch = r.f64();
      v.yaw = r.f64();
      out = v;
      break;
    }
    case RecordKind::imu: {
      fusion::ImuInput v;
      v.t = r.i64();
      v.gyro = r.vec3();
      v.accel = r.vec3();
      out = v;
      break;
    }
    case RecordKind::baro: {
      BaroRecord v;
      if (!get_height(r, v.in)) return DecodeError::bad_value;
      out = v;
      break;
    }
    case RecordKind::rangefinder: {
      RangefinderRecord v;
      if (!get_height(r, v.in)) return DecodeError::bad_value;
      out = v;
      break;
    }
    case RecordKind::mirror_height: {
      MirrorHeightRecord v;
      if (!get_height(r, v.in)) return DecodeError::bad_value;
      out = v;
      break;
    }
    case RecordKind::ground_camera:
    case RecordKind::laser: {
      fusion::OdometryInput v;
      v.t = r.i64();
      v.t_prev = r.i64();
      const std::uint8_t flags = r.u8();
      if (flags > 7) return DecodeError::bad_value;
      v.valid = (flags & 1) != 0;
      v.restart = (flags & 2) != 0;
      v.chain_start = (flags & 4) != 0;
      v.detail = r.u8();
      v.dx = r.f64();
      v.dy = r.f64();
      v.dyaw = r.f64();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) v.covariance(i, j) = r.f64();
      if (kind == RecordKind::laser) {
        out = LaserRecord{v};
      } else {
        out = v;
      }
      break;
    }
    case RecordKind::tracker: {
      fusion::TrackerInput v;
      v.t = r.i64();
      v.p = r.vec3();
      v.sigma = r.f64();
      out = v;
      break;
    }
    case RecordKind::step: out = StepRecord{r.i64()}; break;
    case RecordKind::estimate: {
      EstimateRecord v;
      v.t = r.i64();
      v.position = r.vec3();
      v.velocity = r.vec3();
      v.yaw = r.f64();
      v.reset_count = r.u32();
      const std::uint8_t flags = r.u8();
      if (flags > 3) return DecodeError::bad_value;
      v.position_valid = (flags & 1) != 0;
      v.height_valid = (flags & 2) != 0;
      out = v;
      break;
    }
  }
  used = 3 + len + 2;
  return DecodeError::none;
}

LogReader::LogReader(std::span<const std::uint8_t> data) : data_(data) {
  if (data_.size() >= sizeof kLogMagic && std::memcmp(data_.data(), kLogMagic, sizeof kLogMagic) == 0) {
    magic_ok_ = true;
    pos_ = sizeof kLogMagic;
  }
}

bool LogReader::next(Record& out) {
  while (pos_ < data_.size()) {
    std::size_t used = 0;
    const DecodeError e = decode(data_.subspan(pos_), out, used);
    if (e == DecodeError::none) {
      pos_ += used;
      ++records_;
      return true;
    }
    ++errors_[static_cast<std::size_t>(e)];
    if (e == DecodeError::truncated) {  // nothing after it can be whole
      skipped_ += data_.size() - pos_;
      pos_ = data_.size();
      return false;
    }
    ++pos_;
    ++skipped_;
  }
  return false;
}

namespace {
struct Feeder {
  fusion::FusionCore& core;
  void operator()(const InitialiseRecord& r) { core.initialise(r.t, r.position, r.yaw, r.velocity); }
  void operator()(const fusion::AttitudeInput& r) { core.push_attitude(r); }
  void operator()(const fusion::ImuInput& r) { core.push_imu(r); }
  void operator()(const BaroRecord& r) { core.push_baro(r.in); }
  void operator()(const RangefinderRecord& r) { core.push_rangefinder(r.in); }
  void operator()(const LaserRecord& r) { core.push_laser(r.in); }
  void operator()(const MirrorHeightRecord& r) { core.push_mirror_height(r.in); }
  void operator()(const fusion::OdometryInput& r) { core.push_ground_camera(r); }
  void operator()(const fusion::TrackerInput& r) { core.push_tracker(r); }
  void operator()(const StepRecord&) {}
  void operator()(const EstimateRecord&) {}
};
}  // namespace

ReplayResult replay_log(std::span<const std::uint8_t> log, fusion::FusionCore& core, bool keep_estimates) {
  ReplayResult res;
  LogReader reader(log);
  Record rec;
  const fusion::FusedEstimate* last = nullptr;
  while (reader.next(rec)) {
    if (const auto* s = std::get_if<StepRecord>(&rec)) {
      last = &core.step(s->now);
      if (keep_estimates) res.estimates.push_back(*last);
      ++res.steps;
    } else if (const auto* e = std::get_if<EstimateRecord>(&rec)) {
      if (last == nullptr) continue;
      ++res.estimates_checked;
      if (!(EstimateRecord::of(*last) == *e)) {
        if (res.mismatches == 0) res.first_mismatch_step = static_cast<std::int64_t>(res.steps) - 1;
        ++res.mismatches;
      }
    } else {
      std::visit(Feeder{core}, rec);
      ++res.inputs;
    }
  }
  return res;
}

std::vector<std::uint8_t> read_log_file(const std::string& path, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = path + ": cannot open";
    return {};
  }
  std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (data.size() < sizeof kLogMagic || std::memcmp(data.data(), kLogMagic, sizeof kLogMagic) != 0) {
    error = path + ": not an estimator log of this format (no MAVELOG2 header; format 1 logs held whole scans)";
    return {};
  }
  return data;
}

}  // namespace estimation::loop
