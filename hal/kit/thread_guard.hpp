#pragma once
// What a thread does with an exception nobody expected: without this a
// std::exception escaping a std::thread's function ends in std::terminate (an
// abort, no word on what failed, a flight image that dies with its motors in
// the ARM7's hands). Every thread entry of ours runs its work inside
// run_guarded(NAME, work): an exception is caught there, one line
//   "PROGRAM: thread NAME: internal error: WHAT"
// goes to stderr, the failure is counted and the first one kept (its thread's
// name and what()) for the program's main thread, and the thread function
// returns, so the thread ends and can be joined. The main thread looks at
// thread_failures() and stops the program cleanly (the flight image: lands
// first, as on a signal); hal::kit::run_main then exits kExitInternal (70)
// whatever the work returned.
//
// Header only; nothing here allocates, locks or throws (the record is fixed
// buffers behind atomics), so it may wrap a real-time loop.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>

namespace hal::kit {

// A thread whose work ended in an exception: its name and what() (cut to fit).
struct ThreadFailure {
  char thread[32] = {};
  char what[224] = {};
};

namespace detail {
struct ThreadFailureRecord {
  std::atomic<std::uint32_t> count{0};
  std::atomic<bool> claimed{false};  // the first failure is being written
  std::atomic<bool> ready{false};    // ... and can be read
  ThreadFailure first;
  char program[64] = {};  // the messages' prefix (set_thread_guard_program; run_main sets it)
};
inline ThreadFailureRecord thread_failure_record;

inline void copy_text(char* out, std::size_t size, const char* in) noexcept {
  std::size_t i = 0;
  for (; in != nullptr && in[i] != '\0' && i + 1 < size; ++i) out[i] = in[i];
  out[i] = '\0';
}

inline void record_thread_failure(const char* thread, const char* what, std::FILE* err) noexcept {
  ThreadFailureRecord& r = thread_failure_record;
  const char* program = r.program[0] != '\0' ? r.program : "program";
  std::fprintf(err, "%s: thread %s: internal error: %s\n", program, thread, what);
  std::fflush(err);
  bool expected = false;
  if (r.claimed.compare_exchange_strong(expected, true, std::memory_order_acq_rel)) {
    copy_text(r.first.thread, sizeof r.first.thread, thread);
    copy_text(r.first.what, sizeof r.first.what, what);
    r.ready.store(true, std::memory_order_release);
  }
  r.count.fetch_add(1, std::memory_order_acq_rel);
}
}  // namespace detail

// The name the guard's lines start with ("inspection-mav"); cut to 63 characters.
inline void set_thread_guard_program(const char* program) noexcept {
  detail::copy_text(detail::thread_failure_record.program, sizeof detail::thread_failure_record.program, program);
}

// Runs work(); returns true when it returned, false when an exception ended it
// (reported, counted and kept as above). `thread` names the thread in the
// report ("urg", "estimation loop").
template <class Work>
bool run_guarded(const char* thread, Work&& work, std::FILE* err = stderr) noexcept {
  try {
    work();
    return true;
  } catch (const std::exception& e) {
    detail::record_thread_failure(thread, e.what(), err);
  } catch (...) {
    detail::record_thread_failure(thread, "an exception that is not a std::exception", err);
  }
  return false;
}

// How many threads' work ended in an exception since the start (or the last clear).
inline std::uint32_t thread_failures() noexcept {
  return detail::thread_failure_record.count.load(std::memory_order_acquire);
}

// The first failure; false when none has been recorded completely yet.
inline bool first_thread_failure(ThreadFailure& out) noexcept {
  if (!detail::thread_failure_record.ready.load(std::memory_order_acquire)) return false;
  out = detail::thread_failure_record.first;
  return true;
}

// Forgets the failures (tests; a program never needs it). Not while a guarded thread may fail.
inline void clear_thread_failures() noexcept {
  detail::ThreadFailureRecord& r = detail::thread_failure_record;
  r.ready.store(false, std::memory_order_release);
  r.first = ThreadFailure{};
  r.count.store(0, std::memory_order_release);
  r.claimed.store(false, std::memory_order_release);
}

}  // namespace hal::kit
