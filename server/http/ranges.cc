#include "http/ranges.h"

#include <algorithm>

namespace platoonlab::http {

std::optional<Slice> Resolve(ByteRange r, size_t size) {
  const auto n = static_cast<int64_t>(size);
  if (r.first < 0) {  // the last `r.last` bytes
    if (r.last <= 0 || n == 0) return std::nullopt;
    const int64_t len = std::min(r.last, n);
    return Slice{static_cast<size_t>(n - len), static_cast<size_t>(len)};
  }
  if (r.first >= n) return std::nullopt;
  const int64_t last = r.last < 0 ? n - 1 : std::min(r.last, n - 1);
  if (last < r.first) return std::nullopt;
  return Slice{static_cast<size_t>(r.first),
               static_cast<size_t>(last - r.first + 1)};
}

std::string ContentRange(Slice s, size_t size) {
  return "bytes " + std::to_string(s.offset) + "-" +
         std::to_string(s.offset + s.length - 1) + "/" + std::to_string(size);
}

}  // namespace platoonlab::http
