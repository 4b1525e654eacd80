#pragma once
// An in-process CAN bus for simulation and tests: every endpoint is a
// hal::CanBus; a frame sent by one endpoint reaches every other open endpoint
// whose filters pass it (not the sender, as SocketCAN without
// CAN_RAW_RECV_OWN_MSGS), stamped with the bus clock at send time.
//
// Waiting: with a real clock a receive waits on a condition variable; with a
// virtual clock a receive that finds nothing moves time to its timeout (the
// lockstep rule of hal::VirtualClock), so a single-threaded simulation of a
// node and its peers runs deterministically.
//
// The link can be taken down (every endpoint sees the error unavailable until it is
// reopened after the link is up again), and each endpoint's queue is bounded
// (overflow drops the newest frame and counts it, like a full socket buffer).
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hal/can_bus.hpp"
#include "hal/clock.hpp"

namespace hal::sim {

class VirtualCanBus {
 public:
  class Endpoint;

  VirtualCanBus(std::string interface_name, Clock& clock, std::size_t queue_capacity = 256);
  ~VirtualCanBus();
  VirtualCanBus(const VirtualCanBus&) = delete;
  VirtualCanBus& operator=(const VirtualCanBus&) = delete;

  // A new endpoint (closed until open(interface_name)). It must not outlive the bus.
  std::unique_ptr<Endpoint> endpoint();

  void set_link_up(bool up);
  bool link_up() const;
  std::uint64_t frames_carried() const;
  std::uint64_t frames_dropped() const;  // receive queues that were full
  const std::string& interface_name() const noexcept { return name_; }
  Clock& clock() noexcept { return clock_; }

 private:
  friend class Endpoint;
  struct Port {
    bool open = false;
    bool down = false;  // saw the link go down since it was opened
    std::vector<CanFilter> filters;
    std::deque<CanFrame> rx;
  };
  void detach(Port* p);

  std::string name_;
  Clock& clock_;
  std::size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Port*> ports_;
  bool link_up_ = true;
  std::uint64_t carried_ = 0;
  std::uint64_t dropped_ = 0;
};

class VirtualCanBus::Endpoint final : public CanBus {
 public:
  explicit Endpoint(VirtualCanBus& bus) : bus_(bus) {}
  ~Endpoint() override;
  kit::Status open(std::string_view interface_name) override;
  void close() noexcept override;
  bool is_open() const noexcept override;
  kit::Status set_filters(std::span<const CanFilter> filters) override;
  kit::Status send(const CanFrame& frame, TimeNs timeout) override;
  kit::Result<bool> receive(CanFrame& out, TimeNs timeout) override;

 private:
  friend class VirtualCanBus;
  kit::Error error(kit::Errc code, const char* reason) const noexcept { return kit::Error(code, bus_.name_, 0, reason); }
  VirtualCanBus& bus_;
  Port port_;
};

}  // namespace hal::sim
