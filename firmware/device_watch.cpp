#include "firmware/device_watch.hpp"

#include <cstring>

namespace firmware {

namespace {

// Every non-zero count of a snapshot's list ("open failed 3, scan stall 1"),
// and in `top` the name of the largest (the reason a line leads with).
std::string nonzero_counts(const std::array<drivers::NamedCount, drivers::DriverStatus::kMaxReasons>& now, std::size_t n,
                  std::string& top) {
  std::string out;
  std::uint64_t best = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (now[i].count == 0) continue;
    if (!out.empty()) out += ", ";
    out += std::string(now[i].name) + " " + std::to_string(now[i].count);
    if (now[i].count > best) {
      best = now[i].count;
      top = std::string(now[i].name);
    }
  }
  return out;
}

}  // namespace

std::size_t DeviceWatch::add(std::string name, std::string path, bool required) {
  Device d;
  d.name = std::move(name);
  d.path = std::move(path);
  d.required = required;
  devices_.push_back(std::move(d));
  return devices_.size() - 1;
}

void DeviceWatch::update(std::size_t i, hal::TimeNs now, const drivers::DriverStatus& s,
                         std::vector<std::string>& lines) {
  Device& d = devices_[i];
  const std::string who = d.name + " (" + d.path + ")";
  const bool up = s.connected && s.published > 0;
  const std::uint64_t faults = s.total_faults(), codec = s.total_codec_errors();
  std::string top;
  const std::string fault_list = nonzero_counts(s.faults, s.fault_count, top);
  std::string codec_top;
  const std::string codec_list = nonzero_counts(s.codec_errors, s.codec_error_count, codec_top);

  if (up && !d.up) {
    lines.push_back("device " + who + " up: " + std::string(s.state) + ", " +
                    (s.connects > 1 ? "reconnected (" + std::to_string(s.connects) + " connects)" : "connected"));
  } else if (!up && d.up) {
    lines.push_back("device " + who + " DOWN: " + std::string(s.state) +
                    (faults > d.faults ? ", " + top : std::string()) + "; the driver keeps retrying");
    d.last_report = now;
  }
  const bool repeat_due = d.last_report == 0 || now - d.last_report >= hal::from_seconds(cfg_.repeat_s);
  if ((faults > d.faults || codec > d.codec) && (repeat_due || top != d.last_reason)) {
    std::string line = "device " + who + (up ? "" : " down") + ": ";
    if (faults > d.faults) line += "faults " + fault_list;
    if (faults > d.faults && !up && s.last_errno != 0) line += " (" + std::string(std::strerror(s.last_errno)) + ")";
    if (codec > d.codec) line += std::string(faults > d.faults ? "; " : "") + "rejected " + codec_list;
    lines.push_back(line);
    d.faults = faults;
    d.codec = codec;
    d.last_report = now;
    d.last_reason = top;
  }
  d.seen = true;
  d.up = up;
  d.answered = d.answered || up;
}

std::uint32_t DeviceWatch::missing_mask() const {
  std::uint32_t m = 0;
  for (std::size_t i = 0; i < devices_.size() && i < 32; ++i) {
    if (devices_[i].required && !devices_[i].up) m |= 1u << i;
  }
  return m;
}

std::string DeviceWatch::missing() const {
  std::string out;
  for (const Device& d : devices_) {
    if (!d.required || d.up) continue;
    if (!out.empty()) out += ", ";
    out += d.name + " (" + (d.answered ? "down" : d.last_reason.empty() ? "never answered" : d.last_reason) + ")";
  }
  return out;
}

std::string DeviceWatch::never_answered() const {
  std::string out;
  for (const Device& d : devices_) {
    if (!d.required || d.answered) continue;
    if (!out.empty()) out += ", ";
    out += d.name + " (" + d.path + ": " + (d.last_reason.empty() ? "never answered" : d.last_reason) + ")";
  }
  return out;
}

}  // namespace firmware
