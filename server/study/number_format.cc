#include "study/number_format.h"

#include <charconv>

namespace platoonlab::study {

std::string FormatNumber(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace platoonlab::study
