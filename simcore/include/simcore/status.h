// Errors as values: simcore never throws across its public API. A Status has a
// code (what kind of failure, so that a caller can decide: retry, refuse,
// report), the field it is about and a message for a person. [[nodiscard]]:
// a Status dropped on the floor does not compile quietly; a caller that means
// to ignore one says so with (void) and a comment.
#ifndef SIMCORE_STATUS_H_
#define SIMCORE_STATUS_H_

#include <string>
#include <utility>

namespace simcore {

class [[nodiscard]] Status {
 public:
  enum class Code {
    kOk,
    kInvalidArgument,    // the input is wrong: fix it and ask again
    kNotFound,           // the thing asked for does not exist
    kBusy,               // a resource is held elsewhere (a lock): try later
    kIoError,            // reading or writing storage failed (disk full, EIO)
    kCorruption,         // stored data is unreadable
    kResourceExhausted,  // a limit (memory, cost, quota) would be exceeded
    kCancelled,          // stopped on purpose (cancel, shutdown)
    kInternal,           // anything else: a bug or an unexpected failure
  };

  Status() = default;  // OK
  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string field, std::string message) {
    return Status(Code::kInvalidArgument, std::move(field), std::move(message));
  }
  static Status NotFound(std::string field, std::string message) {
    return Status(Code::kNotFound, std::move(field), std::move(message));
  }
  static Status Busy(std::string field, std::string message) {
    return Status(Code::kBusy, std::move(field), std::move(message));
  }
  static Status IoError(std::string field, std::string message) {
    return Status(Code::kIoError, std::move(field), std::move(message));
  }
  static Status Corruption(std::string field, std::string message) {
    return Status(Code::kCorruption, std::move(field), std::move(message));
  }
  static Status ResourceExhausted(std::string field, std::string message) {
    return Status(Code::kResourceExhausted, std::move(field),
                  std::move(message));
  }
  static Status Cancelled(std::string field, std::string message) {
    return Status(Code::kCancelled, std::move(field), std::move(message));
  }
  static Status Internal(std::string field, std::string message) {
    return Status(Code::kInternal, std::move(field), std::move(message));
  }
  static Status FromCode(Code code, std::string field, std::string message) {
    return Status(code, std::move(field), std::move(message));
  }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  // The key, option or field the error is about (e.g. "sd.time_headway_s").
  const std::string& field() const { return field_; }
  // Names the value and the valid range, e.g. "-1 is outside [0, 10]".
  const std::string& message() const { return message_; }
  std::string ToString() const {
    return ok() ? std::string("OK") : field_ + ": " + message_;
  }

 private:
  Status(Code code, std::string field, std::string message)
      : code_(code), field_(std::move(field)), message_(std::move(message)) {}
  Code code_ = Code::kOk;
  std::string field_;
  std::string message_;
};

// "invalid argument", "busy", ...: for logs and metrics.
inline const char* StatusCodeName(Status::Code code) {
  switch (code) {
    case Status::Code::kOk:
      return "ok";
    case Status::Code::kInvalidArgument:
      return "invalid argument";
    case Status::Code::kNotFound:
      return "not found";
    case Status::Code::kBusy:
      return "busy";
    case Status::Code::kIoError:
      return "I/O error";
    case Status::Code::kCorruption:
      return "corruption";
    case Status::Code::kResourceExhausted:
      return "resource exhausted";
    case Status::Code::kCancelled:
      return "cancelled";
    case Status::Code::kInternal:
      return "internal";
  }
  return "internal";
}

}  // namespace simcore

#endif  // SIMCORE_STATUS_H_
