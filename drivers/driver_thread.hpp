#pragma once
// The thread a driver runs on when it is not stepped from the caller's own
// loop: start(step) calls step() again and again on a new thread until stop(),
// which joins it. A driver's step blocks at most its poll slice, and that is
// what bounds how long stop() takes. It can be started again after a stop.
//
// An exception escaping a step ends the thread, not the process: it is
// reported with the thread's name (hal/kit/thread_guard.hpp: counted for the
// program's main thread, which stops the program), failed() says so, and
// stop() joins it as usual.
//
// Declare it as the driver's last member (so it is destroyed, and its thread
// joined, before anything the step uses), and still call stop() first in the
// driver's destructor when the destructor itself uses the device.
#include <atomic>
#include <thread>
#include <utility>

#include "hal/kit/thread_guard.hpp"

namespace drivers {

class DriverThread {
 public:
  DriverThread() = default;
  DriverThread(const DriverThread&) = delete;
  DriverThread& operator=(const DriverThread&) = delete;
  ~DriverThread() { stop(); }

  // Does nothing while the thread runs. `name` names the thread in a failure's
  // report (a string that outlives the thread: the driver's name).
  template <typename Step>
  void start(Step step, const char* name = "driver") {
    if (thread_.joinable()) return;
    stop_.store(false, std::memory_order_release);
    failed_.store(false, std::memory_order_release);
    thread_ = std::thread([this, name, step = std::move(step)]() mutable {
      const bool ok = hal::kit::run_guarded(name, [&] {
        while (!stop_.load(std::memory_order_acquire)) step();
      });
      if (!ok) failed_.store(true, std::memory_order_release);
    });
  }
  // Lets the current step finish, then joins; does nothing when not running.
  void stop() {
    stop_.store(true, std::memory_order_release);
    if (thread_.joinable()) thread_.join();
  }
  bool running() const noexcept { return thread_.joinable(); }
  // A step threw: the thread has ended (until the next start()).
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<bool> failed_{false};
  std::thread thread_;
};

}  // namespace drivers
