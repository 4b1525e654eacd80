#pragma once
// One fixed-rate loop on its own real-time thread, publishing a summary of its
// timing through a latest-value buffer that any other thread may read.
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "hal/posix/realtime.hpp"
#include "hal/rate_executive.hpp"
#include "hal/triple_buffer.hpp"

namespace firmware {

struct LoopStatus {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;
  std::uint64_t resyncs = 0;
  hal::TimeNs lateness_p50 = 0;
  hal::TimeNs lateness_p99 = 0;
  hal::TimeNs lateness_max = 0;
  hal::TimeNs exec_max = 0;
  bool realtime = false;  // SCHED_FIFO was granted
};

class LoopThread {
 public:
  LoopThread(std::string name, hal::Clock& clock, double rate_hz, hal::posix::RealtimeConfig rt);
  ~LoopThread();
  LoopThread(const LoopThread&) = delete;
  LoopThread& operator=(const LoopThread&) = delete;

  hal::RateExecutive& executive() noexcept { return exec_; }
  double rate_hz() const noexcept { return rate_hz_; }
  // Adds the step that publishes status(); call after the loop's own steps.
  void start();
  void stop_and_join();
  const LoopStatus& status() noexcept { return status_.read(); }
  // A step threw (hal/kit/thread_guard.hpp): the loop has stopped running.
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }

 private:
  hal::RateExecutive exec_;
  double rate_hz_;
  hal::posix::RealtimeConfig rt_;
  hal::TripleBuffer<LoopStatus> status_;
  bool realtime_granted_ = false;
  std::string thread_name_;  // "control loop": the name in a failure's report
  std::atomic<bool> failed_{false};
  std::thread thread_;
};

}  // namespace firmware
