#include "hal/sim/emulators/urg/urg_emulator.hpp"

#include <algorithm>
#include <cerrno>

namespace hal::sim {
namespace {

char sum_of(const std::string& s) {
  unsigned sum = 0;
  for (const char c : s) sum += static_cast<unsigned char>(c);
  return static_cast<char>((sum & 0x3Fu) + 0x30u);
}

std::string encode(std::uint32_t v, int chars) {
  std::string out(static_cast<std::size_t>(chars), '0');
  for (int i = chars - 1; i >= 0; --i) {
    out[static_cast<std::size_t>(i)] = static_cast<char>(0x30 + (v & 0x3F));
    v >>= 6;
  }
  return out;
}

bool all_digits(const std::string& s, std::size_t from, std::size_t n) {
  if (s.size() < from + n) return false;
  return std::all_of(s.begin() + static_cast<long>(from), s.begin() + static_cast<long>(from + n),
                     [](char c) { return c >= '0' && c <= '9'; });
}

int number(const std::string& s, std::size_t from, std::size_t n) { return std::stoi(s.substr(from, n)); }

}  // namespace

UrgEmulator::UrgEmulator(UrgEmulatorConfig config, UrgScanSource source)
    : SerialDeviceEmulator(config.link_path, Stall::hold), config_(std::move(config)), source_(std::move(source)) {}

UrgEmulator::~UrgEmulator() { stop(); }

std::vector<std::pair<std::uint32_t, TimeNs>> UrgEmulator::scan_times() const {
  std::lock_guard<std::mutex> lock(times_mutex_);
  return times_;
}

void UrgEmulator::power_up(TimeNs now) {
  scip2_ = !config_.boots_in_scip11;
  laser_on_ = false;
  stream_echo_.clear();
  streaming_.store(false);
  boot_ = now;
  line_.clear();
}

std::uint32_t UrgEmulator::sensor_ms(TimeNs now) const {
  const double elapsed_ms = static_cast<double>(now - boot_) * 1e-6 * (1.0 + config_.clock_drift_ppm * 1e-6);
  return (config_.clock_start_ms + static_cast<std::uint32_t>(elapsed_ms)) & 0xFFFFFFu;
}

void UrgEmulator::serve(TimeNs wait) {
  std::uint8_t buf[256];
  TimeNs now = time_now();
  if (!stream_echo_.empty() && next_scan_ - now < wait) wait = std::max<TimeNs>(next_scan_ - now, 0);
  const long n = line().read(buf, sizeof buf, wait);
  now = time_now();
  for (long i = 0; i < n; ++i) {
    const char c = static_cast<char>(buf[i]);
    if (c == '\n') {
      commands_.fetch_add(1);
      on_command(line_, now);
      line_.clear();
    } else if (line_.size() < 64) {
      line_.push_back(c);
    }
  }
  if (!stream_echo_.empty() && now >= next_scan_) {
    // The scan was measured at its scheduled time: a real scanner's
    // revolution is not late because this thread woke late (under load it
    // does, and stamping the wake-up time made scans look 93 ms apart).
    send_scan(next_scan_);
    const TimeNs period = 60 * kNsPerS / config_.scan_rpm;
    next_scan_ += period;
    if (next_scan_ < now) next_scan_ = now + period;  // fell behind: no burst
  }
}

void UrgEmulator::reply(const std::string& echo, const std::string& status,
                        const std::vector<std::string>& data_lines) {
  std::string out = echo;
  if (wrong_replies_.load() > 0) {
    wrong_replies_.fetch_sub(1);
    out = echo == "VV" ? "PP" : "VV";  // the answer to another command
  }
  out += '\n';
  out += status;
  if (status.size() == 2) out += sum_of(status);
  out += '\n';
  for (const std::string& l : data_lines) {
    out += l;
    out += sum_of(l);
    out += '\n';
  }
  out += '\n';
  write(out);
}

void UrgEmulator::info_reply(const std::string& echo, const std::vector<std::pair<std::string, std::string>>& lines) {
  std::string out = echo;
  if (wrong_replies_.load() > 0) {
    wrong_replies_.fetch_sub(1);
    out = echo == "VV" ? "PP" : "VV";
  }
  out += "\n00P\n";
  for (const auto& [name, value] : lines) {
    const std::string body = name + ":" + value;
    out += body + ";" + sum_of(body) + "\n";
  }
  out += '\n';
  write(out);
}

void UrgEmulator::on_command(const std::string& cmd, TimeNs now) {
  if (cmd.empty()) return;
  if (!scip2_) {  // SCIP 1.1 understands only the switch (here)
    if (cmd == "SCIP2.0") {
      scip2_ = true;
      write("SCIP2.0\n0\n\n");
    } else {
      write(cmd + "\nE\n\n");
    }
    return;
  }
  const std::string sym = cmd.substr(0, 2);
  if (cmd == "SCIP2.0") {
    reply(cmd, "0E");
  } else if (cmd == "VV") {
    info_reply(cmd, {{"VEND", "Hokuyo Automatic Co.,Ltd."},
                     {"PROD", "SOKUIKI Sensor URG-04LX-UG01"},
                     {"FIRM", "3.4.03(17/Dec./2012)"},
                     {"PROT", "SCIP 2.0"},
                     {"SERI", config_.serial}});
  } else if (cmd == "PP") {
    const bool wrong = wrong_params_.load();
    info_reply(cmd, {{"MODL", wrong ? std::string("UTM-30LX(Hokuyo Automatic Co.,Ltd.)") : config_.model},
                     {"DMIN", std::to_string(config_.dmin)},
                     {"DMAX", std::to_string(wrong ? 30000 : config_.dmax)},
                     {"ARES", std::to_string(wrong ? 1440 : config_.ares)},
                     {"AMIN", std::to_string(wrong ? 0 : config_.amin)},
                     {"AMAX", std::to_string(wrong ? 1080 : config_.amax)},
                     {"AFRT", std::to_string(wrong ? 540 : config_.afrt)},
                     {"SCAN", std::to_string(wrong ? 2400 : config_.scan_rpm)}});
  } else if (cmd == "II") {
    info_reply(cmd, {{"MODL", config_.model},
                     {"LASR", laser_on_ ? "ON" : "OFF"},
                     {"SCSP", "Initial(600[rpm])"},
                     {"MESM", "Measuring by Normal Mode"},
                     {"SBPS", "USB only"},
                     {"TIME", encode(sensor_ms(now), 4)},
                     {"STAT", "sensor is working normally"}});
  } else if (cmd == "BM") {
    if (laser_broken_.load()) {
      reply(cmd, "01");
    } else if (laser_on_) {
      reply(cmd, "02");
    } else {
      laser_on_ = true;
      reply(cmd, "00");
    }
  } else if (cmd == "QT" || cmd == "RS") {
    laser_on_ = false;
    stream_echo_.clear();
    streaming_.store(false);
    reply(cmd, "00");
  } else if (sym == "TM") {
    reply(cmd, "00");
  } else if (sym == "MD" || sym == "MS" || sym == "GD" || sym == "GS") {
    const bool continuous = sym[0] == 'M';
    const std::size_t body = continuous ? 15 : 12;
    const std::size_t tag = cmd.find(';');
    const std::size_t params_end = tag == std::string::npos ? cmd.size() : tag;
    if (params_end != body || !all_digits(cmd, 2, body - 2)) {
      reply(cmd, "04");  // parameter error
      return;
    }
    const int start = number(cmd, 2, 4);
    const int end = number(cmd, 6, 4);
    const int cluster = std::max(1, number(cmd, 10, 2));
    if (start > end || end > static_cast<int>(kSteps) - 1) {
      reply(cmd, "01");
      return;
    }
    if (laser_broken_.load()) {
      reply(cmd, "50");
      return;
    }
    stream_start_ = start;
    stream_end_ = end;
    stream_cluster_ = cluster;
    stream_two_char_ = sym[1] == 'S';
    if (!continuous) {  // single scan, laser must be on
      if (!laser_on_) {
        reply(cmd, "10");
        return;
      }
      stream_echo_ = cmd;
      stream_remaining_ = 1;
      send_scan(now);
      stream_echo_.clear();
      return;
    }
    laser_on_ = true;
    stream_remaining_ = number(cmd, 13, 2);
    stream_echo_ = cmd;
    streaming_.store(true);
    reply(cmd, "00");
    next_scan_ = now + 60 * kNsPerS / config_.scan_rpm;
  } else {
    reply(cmd, "0E");  // unknown command
  }
}

void UrgEmulator::send_scan(TimeNs now) {
  const bool continuous = stream_echo_[0] == 'M';
  if (hardware_error_.exchange(false)) {
    reply(stream_echo_, "50");
    stream_echo_.clear();
    streaming_.store(false);
    laser_on_ = false;
    return;
  }
  std::uint16_t values[kSteps] = {};
  source_(scan_index_++, values, kSteps);
  const std::uint32_t stamp = sensor_ms(now);
  {
    std::lock_guard<std::mutex> lock(times_mutex_);
    times_.emplace_back(stamp, now);
    if (times_.size() > 4096) times_.erase(times_.begin(), times_.begin() + 1024);
  }
  // Data: one value per cluster (the cluster's smallest valid range, as the device does).
  std::string data;
  const int width = stream_two_char_ ? 2 : 3;
  for (int s = stream_start_; s <= stream_end_; s += stream_cluster_) {
    std::uint32_t v = values[s];
    for (int k = 1; k < stream_cluster_ && s + k <= stream_end_; ++k) {
      const std::uint32_t w = values[s + k];
      if (w >= 20 && (v < 20 || w < v)) v = w;
    }
    if (stream_two_char_ && v > 4095) v = 4095;
    data += encode(v, width);
  }
  std::string echo = stream_echo_;
  if (continuous && stream_remaining_ > 0) {
    --stream_remaining_;
    const char tail[2] = {static_cast<char>('0' + stream_remaining_ / 10 % 10),
                          static_cast<char>('0' + stream_remaining_ % 10)};
    echo.replace(13, 2, tail, 2);
  }
  std::string out = echo + "\n";
  const std::string status = continuous ? "99" : "00";
  out += status + sum_of(status) + "\n";
  const std::string ts = encode(stamp, 4);
  out += ts + sum_of(ts) + "\n";
  for (std::size_t i = 0; i < data.size(); i += 64) {
    const std::string l = data.substr(i, 64);
    char sum = sum_of(l);
    if (corrupt_lines_.load() > 0) {
      corrupt_lines_.fetch_sub(1);
      sum = static_cast<char>(0x30 + ((sum - 0x30 + 1) & 0x3F));
    }
    out += l + sum + "\n";
  }
  out += "\n";
  if (truncate_scans_.load() > 0) {
    truncate_scans_.fetch_sub(1);
    out.resize(out.size() / 2 + 7);  // somewhere inside a data line; the rest is lost
  }
  const int garbage = garbage_bytes_.exchange(0);
  if (garbage > 0) {
    std::string g;
    for (int i = 0; i < garbage; ++i) {
      rng_ = rng_ * 1664525u + 1013904223u;
      g += static_cast<char>(rng_ >> 24);
    }
    out = g + out;
  }
  // The requested number of scans is done: say so before the last scan's
  // bytes go out, so whoever has read them sees the stream ended.
  if (continuous && stream_remaining_ == 0 && stream_echo_.substr(13, 2) != "00") {
    stream_echo_.clear();
    streaming_.store(false);
  }
  scans_sent_.fetch_add(1);
  write(out);
}

}  // namespace hal::sim
