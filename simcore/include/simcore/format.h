// Numbers in text: how simcore's messages and the service's CSV and errors
// write a double.
#ifndef SIMCORE_FORMAT_H_
#define SIMCORE_FORMAT_H_

#include <charconv>
#include <string>

namespace simcore {

// The shortest form that reads back exactly (0.1 -> "0.1", 1e-05 -> "1e-05").
inline std::string FormatNumber(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace simcore

#endif  // SIMCORE_FORMAT_H_
