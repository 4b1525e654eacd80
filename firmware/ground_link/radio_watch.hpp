#pragma once
// A serial radio's outages as the log and the surveyor see them (issue 13).
// hal::SerialStreamPort reopens a radio that went away (SerialStreamPort::reopen);
// this watch, stepped after each GroundLink::step with the port under the
// link, turns its counters into one log line when the radio goes and one when
// it is back, and then queues a STATUSTEXT on the link (nothing reaches the
// ground station while the radio is gone: it learns of the outage after it).
// No allocation, no system call: it compares counters.
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "firmware/ground_link/ground_link.hpp"
#include "hal/serial_stream_port.hpp"

namespace firmware {

class RadioWatch {
 public:
  // True when the radio went away or came back since the last call: `line`
  // (NUL-terminated, at most size) says which; a return also queues the
  // STATUSTEXT `radio back after S s (reopen N)` (warning) on `link`.
  bool step(const hal::SerialStreamPort& port, GroundLink& link, char* line, std::size_t size) noexcept {
    const hal::SerialStreamCounters& c = port.counters();
    if (c.reopens != reopens_) {
      reopens_ = c.reopens;
      losses_ = c.losses;
      const double s = static_cast<double>(port.last_outage()) * 1e-9;
      char text[51];
      std::snprintf(text, sizeof text, "radio back after %.1f s (reopen %llu)", s,
                    static_cast<unsigned long long>(c.reopens));
      link.queue_statustext(mav::kSeverityWarning, text);
      std::snprintf(line, size, "ground link radio back after %.1f s: reopened (%llu reopens, %llu attempts)", s,
                    static_cast<unsigned long long>(c.reopens), static_cast<unsigned long long>(c.reopen_attempts));
      return true;
    }
    if (c.losses != losses_) {
      losses_ = c.losses;
      std::snprintf(line, size, "ground link radio went away (loss %llu): reopening it until it is back",
                    static_cast<unsigned long long>(c.losses));
      return true;
    }
    return false;
  }

 private:
  std::uint64_t losses_ = 0, reopens_ = 0;
};

}  // namespace firmware
