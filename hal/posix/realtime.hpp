#pragma once
// Real-time set-up of the calling thread: SCHED_FIFO priority, CPU affinity,
// locked memory and a pre-faulted stack. Each step the system refuses (not
// root, no CAP_SYS_NICE, a CPU that does not exist) is reported once per
// process through the sink and the program goes on without it.
#include <cstddef>
#include <functional>
#include <string_view>

namespace hal::posix {

struct RealtimeConfig {
  int fifo_priority = 0;          // 1..99 for SCHED_FIFO; 0 keeps the default scheduler
  int cpu = -1;                   // pin to this CPU; -1 leaves affinity alone
  bool lock_memory = false;       // mlockall(MCL_CURRENT | MCL_FUTURE), once per process
  std::size_t prefault_stack = 0; // bytes of this thread's stack to touch now
};

struct RealtimeResult {
  bool fifo = false;
  bool affinity = false;
  bool memory_locked = false;
  bool stack_prefaulted = false;
};

// Receives one line per refused step, e.g. "SCHED_FIFO 80 refused: Operation not permitted".
using RealtimeReportSink = std::function<void(std::string_view)>;

RealtimeResult configure_realtime_thread(const RealtimeConfig& config, const RealtimeReportSink& report);

}  // namespace hal::posix
