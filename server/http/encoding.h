// Response compression chosen by the server itself. cpp-httplib 0.11.4 picks
// brotli at its slowest quality whenever "br" appears anywhere in
// Accept-Encoding (every browser sends it): a 1 MB JSON answer then takes ~2 s
// to compress. We take the client's header away from httplib and compress
// with gzip at level 1 (~100 MB/s, typically 5-10x smaller for our JSON and
// CSV), or not at all.
#ifndef PLATOONLAB_HTTP_ENCODING_H_
#define PLATOONLAB_HTTP_ENCODING_H_

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace platoonlab::http {

inline constexpr int kGzipLevel = 1;  // [-] zlib level 1..9: fastest
inline constexpr size_t kMinCompressBytes =
    1024;  // [bytes] smaller bodies go as they are

// True when the Accept-Encoding value accepts gzip: "gzip" or "*" with a
// q-value above 0 (RFC 9110 section 12.5.3); "gzip;q=0" refuses it.
bool AcceptsGzip(std::string_view accept_encoding);

// JSON, JavaScript, CSV, SVG and text/*: what compresses well.
bool IsCompressible(std::string_view content_type);

// The gzip member (RFC 1952) of `data`, at kGzipLevel.
std::string GzipBytes(std::string_view data);

// Compresses a stream piece by piece into `out`; Finish() writes the trailer.
// Each call returns false when `out` does (the client has gone).
class GzipWriter {
 public:
  using Sink = std::function<bool(std::string_view)>;
  explicit GzipWriter(Sink out);
  ~GzipWriter();
  GzipWriter(const GzipWriter&) = delete;
  GzipWriter& operator=(const GzipWriter&) = delete;

  bool Write(std::string_view piece);
  bool Finish();

 private:
  bool Deflate(std::string_view in, int flush);
  struct State;
  std::unique_ptr<State> state_;
  Sink out_;
};

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_ENCODING_H_
