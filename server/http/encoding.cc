#include "http/encoding.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <optional>

namespace platoonlab::http {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

bool EqualsLower(std::string_view s, std::string_view lower) {
  return s.size() == lower.size() &&
         std::equal(s.begin(), s.end(), lower.begin(), [](char a, char b) {
           return std::tolower(static_cast<unsigned char>(a)) == b;
         });
}

// The weight of one element "coding;q=0.5": 1 without q, 0 for q=0[.000].
double Weight(std::string_view params) {
  while (!params.empty()) {
    const size_t semi = params.find(';');
    std::string_view p = Trim(params.substr(0, semi));
    params = semi == std::string_view::npos ? std::string_view()
                                            : params.substr(semi + 1);
    if (p.size() >= 2 && (p[0] == 'q' || p[0] == 'Q') && p[1] == '=') {
      const std::string q(Trim(p.substr(2)));
      char* end = nullptr;
      const double v = std::strtod(q.c_str(), &end);
      if (end == q.c_str()) return 0;  // an unreadable weight accepts nothing
      return v;
    }
  }
  return 1;
}

}  // namespace

bool AcceptsGzip(std::string_view header) {
  std::optional<double> gzip, any;
  while (!header.empty()) {
    const size_t comma = header.find(',');
    std::string_view element = header.substr(0, comma);
    header = comma == std::string_view::npos ? std::string_view()
                                             : header.substr(comma + 1);
    const size_t semi = element.find(';');
    const std::string_view coding = Trim(element.substr(0, semi));
    const double w =
        semi == std::string_view::npos ? 1.0 : Weight(element.substr(semi + 1));
    if (EqualsLower(coding, "gzip") || EqualsLower(coding, "x-gzip")) {
      gzip = std::max(gzip.value_or(0.0), w);
    } else if (coding == "*") {
      any = w;
    }
  }
  if (gzip) return *gzip > 0;
  return any && *any > 0;
}

bool IsCompressible(std::string_view type) {
  type = type.substr(0, type.find(';'));
  return type.rfind("text/", 0) == 0 || type == "application/json" ||
         type == "application/problem+json" ||
         type == "application/javascript" || type == "image/svg+xml";
}

struct GzipWriter::State {
  z_stream z{};
  bool ok = false;
};

GzipWriter::GzipWriter(Sink out)
    : state_(std::make_unique<State>()), out_(std::move(out)) {
  // windowBits 15 + 16: a gzip header and trailer; memLevel 8 is zlib's
  // default.
  state_->ok = deflateInit2(&state_->z, kGzipLevel, Z_DEFLATED, 15 + 16, 8,
                            Z_DEFAULT_STRATEGY) == Z_OK;
}

GzipWriter::~GzipWriter() {
  if (state_->ok) deflateEnd(&state_->z);
}

bool GzipWriter::Deflate(std::string_view in, int flush) {
  if (!state_->ok) return false;
  z_stream& z = state_->z;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  char buf[16384];
  int rc = Z_OK;
  do {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = deflate(&z, flush);
    if (rc == Z_STREAM_ERROR) return false;
    const size_t n = sizeof buf - z.avail_out;
    if (n > 0 && !out_(std::string_view(buf, n))) return false;
  } while (z.avail_out == 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
  return true;
}

bool GzipWriter::Write(std::string_view piece) {
  // uInt is 32 bits: feed very large pieces in parts.
  constexpr size_t kPart = size_t{1} << 30;
  while (piece.size() > kPart) {
    if (!Deflate(piece.substr(0, kPart), Z_NO_FLUSH)) return false;
    piece.remove_prefix(kPart);
  }
  return Deflate(piece, Z_NO_FLUSH);
}

bool GzipWriter::Finish() { return Deflate({}, Z_FINISH); }

std::string GzipBytes(std::string_view data) {
  std::string out;
  out.reserve(data.size() / 4 + 64);
  GzipWriter w([&](std::string_view piece) {
    out.append(piece);
    return true;
  });
  if (!w.Write(data) || !w.Finish()) return {};
  return out;
}

}  // namespace platoonlab::http
