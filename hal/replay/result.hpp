#pragma once
// Typed result of reading a file: a value, or an error that names the file
// and the line (1-based; 0 when the error is about the file as a whole).
// Readers never throw on bad input.
#include <string>
#include <utility>
#include <variant>

namespace hal::replay {

struct ReadError {
  std::string file;
  int line = 0;
  std::string reason;

  std::string message() const {
    return line > 0 ? file + ":" + std::to_string(line) + ": " + reason : file + ": " + reason;
  }
};

template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}            // NOLINT: implicit on purpose
  Result(ReadError error) : v_(std::move(error)) {}    // NOLINT
  bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const ReadError& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, ReadError> v_;
};

}  // namespace hal::replay
