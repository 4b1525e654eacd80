#include "estimation/loop/log_writer.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>

#include "hal/kit/thread_guard.hpp"

namespace estimation::loop {

LogWriter::LogWriter(const std::string& path, std::size_t ring_blocks) : ring_(ring_blocks) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    error_ = path + ": " + std::strerror(errno);
    return;
  }
  if (std::fwrite(kLogMagic, 1, sizeof kLogMagic, file_) != sizeof kLogMagic) {
    error_ = path + ": cannot write the header";
    std::fclose(file_);
    file_ = nullptr;
  }
}

LogWriter::~LogWriter() { stop(); }

void LogWriter::start() {
  if (file_ == nullptr || thread_.joinable()) return;
  stop_.store(false);
  // An exception ends the writer's thread, reported by name; stop() still drains and closes.
  thread_ = std::thread([this] { hal::kit::run_guarded("log writer", [this] { run(); }); });
}

void LogWriter::drain() {
  while (ring_.try_pop(block_)) {
    if (std::fwrite(block_.bytes.data(), 1, block_.size, file_) == block_.size) {
      bytes_.fetch_add(block_.size, std::memory_order_relaxed);
    } else {
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

void LogWriter::run() {
  while (!stop_.load(std::memory_order_acquire)) {
    drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void LogWriter::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  if (file_ != nullptr) {
    drain();
    std::fclose(file_);
    file_ = nullptr;
  }
}

}  // namespace estimation::loop
