#pragma once
// A first-in first-out queue of fixed capacity for one thread: storage is
// allocated once at construction, push and pop never allocate. The fusion
// holds each input stream in one until the stream's samples are older than
// the fusion's lag.
#include <cstddef>
#include <memory>

namespace estimation::fusion {

template <typename T>
class FixedQueue {
 public:
  explicit FixedQueue(std::size_t capacity) : capacity_(capacity), slots_(std::make_unique<T[]>(capacity)) {}

  std::size_t capacity() const noexcept { return capacity_; }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == capacity_; }

  // False (and nothing stored) when full.
  bool push(const T& value) {
    if (full()) return false;
    slots_[(head_ + size_) % capacity_] = value;
    ++size_;
    return true;
  }
  const T& front() const { return slots_[head_]; }
  // i-th oldest element, i < size().
  const T& at(std::size_t i) const { return slots_[(head_ + i) % capacity_]; }
  void pop() {
    head_ = (head_ + 1) % capacity_;
    --size_;
  }
  void clear() noexcept { head_ = size_ = 0; }

 private:
  std::size_t capacity_;
  std::unique_ptr<T[]> slots_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace estimation::fusion
