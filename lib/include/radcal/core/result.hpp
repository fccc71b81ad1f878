// Result<T>: the error channel for I/O, configuration and protocol failures.
//
// radcal uses three error channels (see docs/conventions.md, "Conventions for contributors"):
//   - programmer errors (a violated precondition) abort through assert;
//   - numerical failure returns bool or std::optional;
//   - anything caused by the outside world (a file, a device, a user's option) returns a Result
//   that
//     carries an ErrorCode and a message with its context (file, line, what was expected).
// C++20 has no std::expected, so this is the small subset of it that radcal needs.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace radcal {

enum class ErrorCode {
  kInvalidArgument,    // a caller-supplied option or value is out of range
  kNotFound,           // a file, device or key does not exist
  kIoError,            // the operating system refused a read or a write
  kParseError,         // input text or bytes do not follow the expected format
  kUnsupported,        // a valid input that this build cannot handle
  kOutOfRange,         // a query outside the data (time before the first knot, ...)
  kFailedPrecondition  // the object is not in a state that allows the call
};

const char* ToString(ErrorCode code);

/// The failure of an options check `bool IsValid(std::string* error) const`: stores `message` in
/// `*error` when the caller asked for it (error may be null) and returns false, so that each check
/// reads `if (bad) return Fail(error, "what must hold");`.
inline bool Fail(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

struct Error {
  ErrorCode code;
  std::string message;  // complete sentence fragment with context, e.g. "poses.txt:12: expected 8
                        // fields, got 7"

  std::string ToString() const;
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : storage_(std::move(value)) {}  // NOLINT: implicit by design, like std::expected
  Result(Error error) : storage_(std::move(error)) {}  // NOLINT

  bool ok() const { return std::holds_alternative<T>(storage_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    assert(ok());
    return std::get<T>(storage_);
  }
  T& value() & {
    assert(ok());
    return std::get<T>(storage_);
  }
  T&& value() && {
    assert(ok());
    return std::get<T>(std::move(storage_));
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  const Error& error() const {
    assert(!ok());
    return std::get<Error>(storage_);
  }

 private:
  std::variant<T, Error> storage_;
};

/// Result of an operation that produces nothing but may fail.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT

  static Status Ok() { return Status(); }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const {
    assert(!ok_);
    return error_;
  }

 private:
  Error error_{ErrorCode::kInvalidArgument, {}};
  bool ok_ = true;
};

}  // namespace radcal
