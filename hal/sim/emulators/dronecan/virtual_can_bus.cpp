#include "hal/sim/emulators/dronecan/virtual_can_bus.hpp"

#include <algorithm>
#include <chrono>

namespace hal::sim {

VirtualCanBus::VirtualCanBus(std::string interface_name, Clock& clock, std::size_t queue_capacity)
    : name_(std::move(interface_name)), clock_(clock), capacity_(queue_capacity) {}

VirtualCanBus::~VirtualCanBus() = default;

std::unique_ptr<VirtualCanBus::Endpoint> VirtualCanBus::endpoint() {
  auto e = std::make_unique<Endpoint>(*this);
  std::lock_guard lock(mu_);
  ports_.push_back(&e->port_);
  return e;
}

void VirtualCanBus::detach(Port* p) {
  std::lock_guard lock(mu_);
  ports_.erase(std::remove(ports_.begin(), ports_.end(), p), ports_.end());
}

void VirtualCanBus::set_link_up(bool up) {
  std::lock_guard lock(mu_);
  link_up_ = up;
  if (!up) {
    for (Port* p : ports_) {
      if (p->open) {
        p->down = true;
        p->rx.clear();
      }
    }
  }
  cv_.notify_all();
}

bool VirtualCanBus::link_up() const {
  std::lock_guard lock(mu_);
  return link_up_;
}
std::uint64_t VirtualCanBus::frames_carried() const {
  std::lock_guard lock(mu_);
  return carried_;
}
std::uint64_t VirtualCanBus::frames_dropped() const {
  std::lock_guard lock(mu_);
  return dropped_;
}

VirtualCanBus::Endpoint::~Endpoint() { bus_.detach(&port_); }

kit::Status VirtualCanBus::Endpoint::open(std::string_view interface_name) {
  std::lock_guard lock(bus_.mu_);
  port_.open = false;
  port_.rx.clear();
  if (interface_name != bus_.name_) return kit::Error(kit::Errc::not_found, interface_name, 0, "no such interface");
  if (!bus_.link_up_) return error(kit::Errc::unavailable, "the link is down");
  port_.open = true;
  port_.down = false;
  port_.filters.clear();
  return {};
}

void VirtualCanBus::Endpoint::close() noexcept {
  std::lock_guard lock(bus_.mu_);
  port_.open = false;
  port_.rx.clear();
}

bool VirtualCanBus::Endpoint::is_open() const noexcept {
  std::lock_guard lock(bus_.mu_);
  return port_.open;
}

kit::Status VirtualCanBus::Endpoint::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters) return error(kit::Errc::invalid_argument, "more than 16 filters");
  std::lock_guard lock(bus_.mu_);
  if (!port_.open) return error(kit::Errc::failed_precondition, "set_filters on a closed bus");
  port_.filters.assign(filters.begin(), filters.end());
  return {};
}

kit::Status VirtualCanBus::Endpoint::send(const CanFrame& frame, TimeNs) {
  if (frame.len > 8 || (frame.id & ~(frame.extended ? kCanExtendedIdMask : kCanStandardIdMask)) != 0) {
    return error(kit::Errc::invalid_argument, "send: a frame longer than 8 bytes or an id out of range");
  }
  const TimeNs now = bus_.clock_.now();
  std::lock_guard lock(bus_.mu_);
  if (!port_.open) return error(kit::Errc::failed_precondition, "send on a closed bus");
  if (port_.down || !bus_.link_up_) return error(kit::Errc::unavailable, "send: the link is down");
  CanFrame f = frame;
  f.timestamp = now;
  for (Port* p : bus_.ports_) {
    if (p == &port_ || !p->open || p->down) continue;
    const bool pass = p->filters.empty() || std::any_of(p->filters.begin(), p->filters.end(),
                                                        [&](const CanFilter& flt) { return can_filter_accepts(flt, f); });
    if (!pass) continue;
    if (p->rx.size() >= bus_.capacity_) {
      ++bus_.dropped_;
      continue;
    }
    p->rx.push_back(f);
  }
  ++bus_.carried_;
  bus_.cv_.notify_all();
  return {};
}

kit::Result<bool> VirtualCanBus::Endpoint::receive(CanFrame& out, TimeNs timeout) {
  const bool is_virtual = bus_.clock_.is_virtual();
  const TimeNs deadline = bus_.clock_.now() + (timeout > 0 ? timeout : 0);
  std::unique_lock lock(bus_.mu_);
  auto ready = [&] { return !port_.open || port_.down || !port_.rx.empty(); };
  if (!ready() && timeout > 0) {
    if (is_virtual) {
      lock.unlock();
      bus_.clock_.sleep_until(deadline);
      lock.lock();
    } else {
      bus_.cv_.wait_for(lock, std::chrono::nanoseconds(timeout), ready);
    }
  }
  if (!port_.open) return error(kit::Errc::failed_precondition, "receive on a closed bus");
  if (port_.down) return error(kit::Errc::unavailable, "receive: the link is down");
  if (port_.rx.empty()) return false;
  out = port_.rx.front();
  port_.rx.pop_front();
  return true;
}

}  // namespace hal::sim
