#pragma once
// Errors as values at module boundaries (STYLE.md, point 2). A Status is ok or carries a
// code and a message; StatusOr<T> is a value or the Status that explains why there is none.
// For errors that reach people or clients a Status may also carry a short machine-readable
// reason ("time_in_future") and the field to blame, as a JSON pointer into the caller's
// input ("/samples/2/time"); the API layer alone turns codes into HTTP statuses.
// Thread-safety: plain values, safe to copy between threads.

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace heatmpc {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // the caller passed something outside the documented domain
  kMalformed,           // the input is not well-formed at all (not JSON, not UTF-8)
  kNotFound,            // a named thing (room, house, file) does not exist
  kFailedPrecondition,  // the object is not in a state that allows the call
  kOutOfRange,          // a time or index outside what is stored or supported
  kResourceExhausted,   // the input is larger than a configured limit
  kInternal,            // a bug or an unexpected failure of a library we call
  kUnavailable,         // a resource (file, solver) could not be used right now
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // Short machine-readable reason, e.g. "time_in_future"; empty when none was given.
  const std::string& reason() const { return reason_; }
  // JSON pointer of the field to blame in the caller's input; empty when no single one is.
  const std::string& field() const { return field_; }
  Status WithReason(std::string reason) && {
    reason_ = std::move(reason);
    return std::move(*this);
  }
  Status WithField(std::string field) && {
    field_ = std::move(field);
    return std::move(*this);
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::string reason_;
  std::string field_;
};

inline Status InvalidArgument(std::string message) {
  return Status(StatusCode::kInvalidArgument, std::move(message));
}
inline Status Malformed(std::string message) {
  return Status(StatusCode::kMalformed, std::move(message));
}
inline Status ResourceExhausted(std::string message) {
  return Status(StatusCode::kResourceExhausted, std::move(message));
}
inline Status NotFound(std::string message) {
  return Status(StatusCode::kNotFound, std::move(message));
}
inline Status FailedPrecondition(std::string message) {
  return Status(StatusCode::kFailedPrecondition, std::move(message));
}
inline Status OutOfRange(std::string message) {
  return Status(StatusCode::kOutOfRange, std::move(message));
}
inline Status Internal(std::string message) {
  return Status(StatusCode::kInternal, std::move(message));
}
inline Status Unavailable(std::string message) {
  return Status(StatusCode::kUnavailable, std::move(message));
}

template <typename T>
class StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}          // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {}  // NOLINT: implicit by design

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const T& operator*() const& { return *value_; }
  T& operator*() & { return *value_; }
  const T* operator->() const { return &*value_; }
  T* operator->() { return &*value_; }

 private:
  std::optional<T> value_;
  Status status_ = Status(StatusCode::kInternal, "StatusOr holds no value");
};

}  // namespace heatmpc
