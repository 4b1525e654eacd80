#pragma once
// The thread a driver runs on when it is not stepped from the caller's own
// loop: start(step) calls step() again and again on a new thread until stop(),
// which joins it. A driver's step blocks at most its poll slice, and that is
// what bounds how long stop() takes. It can be started again after a stop.
//
// Declare it as the driver's last member (so it is destroyed, and its thread
// joined, before anything the step uses), and still call stop() first in the
// driver's destructor when the destructor itself uses the device.
#include <atomic>
#include <thread>
#include <utility>

namespace drivers {

class DriverThread {
 public:
  DriverThread() = default;
  DriverThread(const DriverThread&) = delete;
  DriverThread& operator=(const DriverThread&) = delete;
  ~DriverThread() { stop(); }

  // Does nothing while the thread runs.
  template <typename Step>
  void start(Step step) {
    if (thread_.joinable()) return;
    stop_.store(false, std::memory_order_release);
    thread_ = std::thread([this, step = std::move(step)]() mutable {
      while (!stop_.load(std::memory_order_acquire)) step();
    });
  }
  // Lets the current step finish, then joins; does nothing when not running.
  void stop() {
    stop_.store(true, std::memory_order_release);
    if (thread_.joinable()) thread_.join();
  }
  bool running() const noexcept { return thread_.joinable(); }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace drivers
