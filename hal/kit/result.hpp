#pragma once
// One way to say "a value, or why not": Result<T> holds a T or an Error;
// Status (Result<void>) holds nothing or an Error. An Error is a code (what
// kind of failure, for a caller that reacts to it) and a message (for a
// person): the reason, and optionally the place it is about (a file, a
// device, a key) with a line. The text lives inside the Error (fixed
// capacity, cut with "..." when longer), so making, copying and reading one
// never allocates or throws: usable in noexcept and loop code. Reading the
// value of a Result that holds an error is a programming error and aborts.
//
// Codecs (drivers/urg SCIP, drivers/asctec, drivers/dronecan,
// drivers/mavlink) speak it this way, one idiom for all:
//   - each names the ways bytes can be bad in an enum of its own (snake_case,
//     `none` first, `count` last, to_string()): the kind indexes the
//     per-kind counters the decoder and its driver keep, and it is a finer
//     word than Errc, so it stays;
//   - a decoder fed byte by byte answers each byte with an event, a value
//     ("needs more bytes" is the normal outcome, as a receive's `false`);
//     after an error event last_error() is the kind and error() the house
//     Error, made on demand by codec_error() below (Errc::invalid_data, the
//     codec as `where`, the kind's text as the reason): nothing is built or
//     copied per byte;
//   - a decode of a whole payload returns Result<T>, its error codec_error(),
//     unless its caller counts by kind: then it returns the kind, `none` for
//     success, as the estimator log's LogReader::decode (estimation/loop)
//     does for the resynchronising reader that counts what it skipped.
// Still to migrate onto it (each has its own idiom today):
//   - hal::SerialResult (hal/serial_port.hpp). The other device interfaces
//     (hal::CanBus, hal::VideoDevice, hal::UsbBus) answer in Status, and a
//     receive or a dequeue in Result<bool>: "nothing within the timeout" is
//     the normal outcome of a loop, so it is a value (false), not an Error;
//   - RateExecutive and FastFloorRenderer, which throw on bad set-up.
// (Results of a computation that are not errors, such as MsacResult or
// UpdateResult, are not meant to move.)
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

namespace hal::kit {

enum class Errc : std::uint8_t {
  invalid_argument,     // the caller's input is wrong (a value out of range, an inconsistent request)
  invalid_data,         // what was read is malformed (a file, a message, a dataset)
  not_found,            // a file, device or key is missing
  io,                   // the system refused (open, read, write)
  unavailable,          // a device or source is not there or not ready
  timeout,
  failed_precondition,  // the state does not allow it now (preflight checks, not armed)
  internal,             // a bug of ours
};
const char* to_string(Errc e) noexcept;

class Error {
 public:
  static constexpr std::size_t kCapacity = 239;  // characters of "where:line: reason"

  Error(Errc code, std::string_view reason) noexcept : Error(code, {}, 0, reason) {}
  // `where`: the file, device or key the error is about; `line` 1-based, 0 for none.
  Error(Errc code, std::string_view where, int line, std::string_view reason) noexcept;

  Errc code() const noexcept { return code_; }
  std::string_view where() const noexcept { return {text_, where_len_}; }
  int line() const noexcept { return line_; }
  std::string_view reason() const noexcept { return {text_ + reason_at_, static_cast<std::size_t>(len_ - reason_at_)}; }
  // "where:line: reason" ("where: reason" without a line, "reason" without a place).
  const char* c_str() const noexcept { return text_; }
  std::string_view view() const noexcept { return {text_, len_}; }
  std::string message() const { return std::string(view()); }  // allocates

 private:
  char text_[kCapacity + 1]{};
  std::uint8_t len_ = 0, where_len_ = 0, reason_at_ = 0;
  Errc code_;
  int line_ = 0;
};

namespace detail {
[[noreturn]] void bad_result_access(const Error* e) noexcept;
}

template <class T>
class [[nodiscard]] Result {
  static_assert(!std::is_same_v<std::remove_cv_t<T>, Error>, "Result<Error> is ambiguous");

 public:
  Result(T value) noexcept(std::is_nothrow_move_constructible_v<T>) : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit on purpose
  Result(Error error) noexcept : v_(std::in_place_index<1>, error) {}  // NOLINT

  bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }

  T& value() & noexcept { return *checked(); }
  const T& value() const& noexcept { return *checked(); }
  T&& value() && noexcept { return std::move(*checked()); }
  T* operator->() noexcept { return checked(); }
  const T* operator->() const noexcept { return checked(); }
  T& operator*() & noexcept { return *checked(); }
  const T& operator*() const& noexcept { return *checked(); }
  template <class U>
  T value_or(U&& fallback) const& {
    return ok() ? *std::get_if<0>(&v_) : static_cast<T>(std::forward<U>(fallback));
  }
  // The error; only when !ok().
  const Error& error() const noexcept {
    const Error* e = std::get_if<1>(&v_);
    if (e == nullptr) detail::bad_result_access(nullptr);
    return *e;
  }

 private:
  T* checked() noexcept {
    if (T* p = std::get_if<0>(&v_)) return p;
    detail::bad_result_access(std::get_if<1>(&v_));
  }
  const T* checked() const noexcept {
    if (const T* p = std::get_if<0>(&v_)) return p;
    detail::bad_result_access(std::get_if<1>(&v_));
  }

  std::variant<T, Error> v_;
};

// A success constructs no Error (only the variant's index is written), so a
// Status returned on every cycle of a loop costs what a small enum did.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() noexcept = default;  // success
  Result(Error error) noexcept : v_(std::in_place_index<1>, error) {}  // NOLINT: implicit on purpose

  bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }
  const Error& error() const noexcept {
    const Error* e = std::get_if<1>(&v_);
    if (e == nullptr) detail::bad_result_access(nullptr);
    return *e;
  }

 private:
  std::variant<std::monostate, Error> v_;
};

using Status = Result<void>;

// The error of a failed system call `what` about `where` (a device, an
// interface): the reason is "what: <strerror(err)>". The Errc is the
// caller's: what an errno means depends on the device.
Error system_call_error(Errc code, std::string_view where, const char* what, int err) noexcept;

// A codec's error kind (an enum with to_string(), found by argument-dependent
// lookup) as an Error: what the bytes were is invalid data; `where` names the
// codec or the message. Builds the text, so call it when an error is
// reported, not per byte.
template <class Kind>
Error codec_error(Kind kind, std::string_view where) noexcept {
  static_assert(std::is_enum_v<Kind>, "a codec's error kind is an enum");
  return Error(Errc::invalid_data, where, 0, to_string(kind));
}

// The error's text, or "" when r holds a value (for a log line or a test's
// message, where asking a good result for its error would abort). Allocates.
template <class T>
std::string error_text(const Result<T>& r) {
  return r ? std::string() : r.error().message();
}

}  // namespace hal::kit
