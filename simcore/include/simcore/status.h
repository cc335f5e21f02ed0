// Errors as values: simcore never throws across its public API.
#ifndef SIMCORE_STATUS_H_
#define SIMCORE_STATUS_H_

#include <string>
#include <utility>

namespace simcore {

class Status {
 public:
  Status() = default;  // OK
  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string field, std::string message) {
    return Status(std::move(field), std::move(message));
  }

  bool ok() const { return !failed_; }
  // The key, option or field the error is about (e.g. "sd.time_headway_s").
  const std::string& field() const { return field_; }
  // Names the value and the valid range, e.g. "-1 is outside [0, 10]".
  const std::string& message() const { return message_; }
  std::string ToString() const {
    return failed_ ? field_ + ": " + message_ : std::string("OK");
  }

 private:
  Status(std::string field, std::string message)
      : failed_(true), field_(std::move(field)), message_(std::move(message)) {}
  bool failed_ = false;
  std::string field_;
  std::string message_;
};

}  // namespace simcore

#endif  // SIMCORE_STATUS_H_
