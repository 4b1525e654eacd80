#include "firmware/loop_thread.hpp"

#include <cstdio>
#include <string_view>
#include <utility>

#include "hal/kit/thread_guard.hpp"

namespace firmware {

LoopThread::LoopThread(std::string name, hal::Clock& clock, double rate_hz, hal::posix::RealtimeConfig rt)
    : exec_(std::move(name), clock, hal::period_from_hz(rate_hz)), rate_hz_(rate_hz), rt_(rt) {}

LoopThread::~LoopThread() { stop_and_join(); }

void LoopThread::start() {
  exec_.add_step("publish-status", [this](const hal::Tick&) {
    const hal::LoopTiming& t = exec_.timing();
    LoopStatus& s = status_.back();
    s.cycles = t.cycles;
    s.overruns = t.overruns;
    s.resyncs = t.resyncs;
    s.lateness_p50 = t.lateness.percentile(0.50);
    s.lateness_p99 = t.lateness.percentile(0.99);
    s.lateness_max = t.lateness.max();
    s.exec_max = t.exec.max();
    s.realtime = realtime_granted_;
    status_.publish();
  });
  thread_name_ = exec_.name() + " loop";
  thread_ = std::thread([this] {
    // A step's exception ends this loop, reported by name; the main thread stops the program.
    const bool ok = hal::kit::run_guarded(thread_name_.c_str(), [this] {
      const auto granted = hal::posix::configure_realtime_thread(rt_, [this](std::string_view line) {
        std::fprintf(stderr, "inspection-mav: %s loop: %.*s (running without it)\n", exec_.name().c_str(),
                     static_cast<int>(line.size()), line.data());
      });
      realtime_granted_ = granted.fifo;
      exec_.run();
    });
    if (!ok) failed_.store(true, std::memory_order_release);
  });
}

void LoopThread::stop_and_join() {
  exec_.request_stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace firmware
