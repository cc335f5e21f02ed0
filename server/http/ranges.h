// Byte ranges (RFC 9110 section 14): the server honours at most one range per
// request, on a GET answer that has its whole body in memory. cpp-httplib
// 0.11.4 would build every requested range into one multipart body (100 ranges
// of a 0.5 MB file: 52 MB), so its parsed list is taken away before routing
// and a request with more than one range gets the whole entity.
#ifndef PLATOONLAB_HTTP_RANGES_H_
#define PLATOONLAB_HTTP_RANGES_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace platoonlab::http {

// One "first-last" of a Range header as cpp-httplib parses it: -1 = absent
// ("500-" has last -1, the suffix "-500" has first -1).
struct ByteRange {
  int64_t first = -1;
  int64_t last = -1;
};

// The bytes a range selects from an entity of `size` bytes.
struct Slice {
  size_t offset = 0;
  size_t length = 0;
};

// The slice, never longer than the entity; nullopt when the range is not
// satisfiable (answered with 416 and "Content-Range: bytes */size").
std::optional<Slice> Resolve(ByteRange range, size_t size);

// "bytes 0-99/1000".
std::string ContentRange(Slice slice, size_t size);

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_RANGES_H_
