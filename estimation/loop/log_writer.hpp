#pragma once
// The estimator log's writer: a thread that takes the loop's blocks out of
// their ring and appends them to a file, so the loop never waits on a disk.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>

#include "estimation/loop/estimator_log.hpp"
#include "hal/kit/result.hpp"
#include "hal/spsc_ring.hpp"

namespace estimation::loop {

class LogWriter {
 public:
  // Opens (truncates) path and writes the header; ok() says whether the file
  // is open, status() why the opening failed (the error names the file).
  LogWriter(const std::string& path, std::size_t ring_blocks = 64);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  bool ok() const noexcept { return file_ != nullptr; }
  const hal::kit::Status& status() const noexcept { return status_; }
  // The ring the loop hands its blocks to.
  hal::SpscRing<LogBlock>& ring() noexcept { return ring_; }
  void start();
  // Writes what is left in the ring, then closes the file.
  void stop();
  std::uint64_t bytes_written() const noexcept { return bytes_.load(std::memory_order_relaxed); }
  std::uint64_t write_errors() const noexcept { return write_errors_.load(std::memory_order_relaxed); }

 private:
  void run();
  void drain();

  hal::SpscRing<LogBlock> ring_;
  std::FILE* file_ = nullptr;
  hal::kit::Status status_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> bytes_{0}, write_errors_{0};
  LogBlock block_;
};

}  // namespace estimation::loop
