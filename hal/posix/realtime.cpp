#include "hal/posix/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>

namespace hal::posix {
namespace {

// Each kind of refusal is reported once per process, however many threads ask.
enum class Refusal { fifo, affinity, mlock, count };
std::atomic<bool> g_reported[static_cast<int>(Refusal::count)];

void report_once(Refusal what, const RealtimeReportSink& sink, const std::string& line) {
  if (!g_reported[static_cast<int>(what)].exchange(true) && sink) sink(line);
}

// Touches `bytes` of stack below the caller's frame so that later growth
// never page-faults inside a loop.
[[gnu::noinline]] void touch_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 4096;
  unsigned char block[kChunk];
  std::memset(block, 1, sizeof block);
  if (bytes > kChunk) touch_stack(bytes - kChunk);
  // Using the block after the call keeps the frame (no tail call) and the writes.
  asm volatile("" : : "r"(block) : "memory");
}

}  // namespace

RealtimeResult configure_realtime_thread(const RealtimeConfig& config, const RealtimeReportSink& report) {
  RealtimeResult result;
  if (config.lock_memory) {
    static std::atomic<bool> locked{false};
    if (locked.load()) {
      result.memory_locked = true;
    } else if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      locked.store(true);
      result.memory_locked = true;
    } else {
      report_once(Refusal::mlock, report, std::string("mlockall refused: ") + std::strerror(errno));
    }
  }
  if (config.cpu >= CPU_SETSIZE) {
    report_once(Refusal::affinity, report,
                "CPU affinity " + std::to_string(config.cpu) + " refused: beyond CPU_SETSIZE");
  } else if (config.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(config.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc == 0) {
      result.affinity = true;
    } else {
      report_once(Refusal::affinity, report,
                  "CPU affinity " + std::to_string(config.cpu) + " refused: " + std::strerror(rc));
    }
  }
  if (config.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = config.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (rc == 0) {
      result.fifo = true;
    } else {
      report_once(Refusal::fifo, report,
                  "SCHED_FIFO " + std::to_string(config.fifo_priority) + " refused: " + std::strerror(rc));
    }
  }
  if (config.prefault_stack > 0) {
    touch_stack(config.prefault_stack);
    result.stack_prefaulted = true;
  }
  return result;
}

}  // namespace hal::posix
