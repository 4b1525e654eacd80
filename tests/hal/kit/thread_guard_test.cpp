// A worker thread's exception is caught at the thread's entry, reported with
// the thread's name and what(), kept for the main thread, and turns the
// program's exit into 70; it never reaches std::terminate.
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

#include "hal/kit/command_line.hpp"
#include "hal/kit/thread_guard.hpp"

namespace {
std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char b[512];
  while (std::fgets(b, sizeof b, f) != nullptr) s += b;
  std::fclose(f);
  return s;
}
}  // namespace

TEST_CASE("a guarded thread that throws ends its work and says which thread and what") {
  hal::kit::clear_thread_failures();
  hal::kit::set_thread_guard_program("prog");
  std::FILE* err = std::tmpfile();
  bool returned = true;
  int steps = 0;
  std::thread t([&] {
    returned = hal::kit::run_guarded(
        "laser worker",
        [&] {
          for (;;) {
            if (++steps == 3) throw std::runtime_error("scan of 0 steps");
          }
        },
        err);
  });
  t.join();  // the thread ended by itself: no std::terminate
  CHECK_FALSE(returned);
  CHECK(steps == 3);
  CHECK(hal::kit::thread_failures() == 1);
  hal::kit::ThreadFailure f;
  REQUIRE(hal::kit::first_thread_failure(f));
  CHECK(std::string(f.thread) == "laser worker");
  CHECK(std::string(f.what) == "scan of 0 steps");
  CHECK(read_all(err) == "prog: thread laser worker: internal error: scan of 0 steps\n");
  hal::kit::clear_thread_failures();
}

TEST_CASE("a guarded thread that returns is no failure and the first of several failures is the one kept") {
  hal::kit::clear_thread_failures();
  std::FILE* err = std::tmpfile();
  CHECK(hal::kit::run_guarded("quiet", [] {}, err));
  CHECK(hal::kit::thread_failures() == 0);
  hal::kit::ThreadFailure f;
  CHECK_FALSE(hal::kit::first_thread_failure(f));
  CHECK_FALSE(hal::kit::run_guarded("control", [] { throw std::logic_error("first"); }, err));
  CHECK_FALSE(hal::kit::run_guarded("camera", [] { throw 7; }, err));
  CHECK(hal::kit::thread_failures() == 2);
  REQUIRE(hal::kit::first_thread_failure(f));
  CHECK(std::string(f.thread) == "control");
  CHECK(std::string(f.what) == "first");
  const std::string text = read_all(err);
  CHECK(text.find("thread camera: internal error: an exception that is not a std::exception\n") != std::string::npos);
  hal::kit::clear_thread_failures();
}

TEST_CASE("a long what is cut to the record and a long thread name too") {
  hal::kit::clear_thread_failures();
  std::FILE* err = std::tmpfile();
  const std::string what(1000, 'w'), name(100, 'n');
  CHECK_FALSE(hal::kit::run_guarded(name.c_str(), [&] { throw std::runtime_error(what); }, err));
  hal::kit::ThreadFailure f;
  REQUIRE(hal::kit::first_thread_failure(f));
  CHECK(std::strlen(f.thread) == sizeof f.thread - 1);
  CHECK(std::strlen(f.what) == sizeof f.what - 1);
  std::fclose(err);
  hal::kit::clear_thread_failures();
}

TEST_CASE("run_main exits 70 when a worker thread failed though the work returned 0") {
  hal::kit::clear_thread_failures();
  std::FILE* err = std::tmpfile();
  const int rc = hal::kit::run_main(
      "prog",
      [err] {
        std::thread t([err] { hal::kit::run_guarded("capture", [] { throw std::runtime_error("disk gone"); }, err); });
        t.join();
        return 0;
      },
      err);
  CHECK(rc == hal::kit::kExitInternal);
  CHECK(read_all(err) ==
        "prog: thread capture: internal error: disk gone\n"
        "prog: internal error: 1 thread failed, the first: capture (disk gone)\n");
  hal::kit::clear_thread_failures();
  err = std::tmpfile();
  CHECK(hal::kit::run_main("prog", [] { return 0; }, err) == 0);  // cleared: a clean run is 0 again
  CHECK(read_all(err).empty());
}
