#include "http/static_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <vector>

#include "api/problem.h"

namespace platoonlab::http {
namespace fs = std::filesystem;

std::string MimeTypeFor(const std::string& path) {
  static const std::map<std::string, std::string> kTypes = {
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".cjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".jpeg", "image/jpeg"},
      {".gif", "image/gif"},
      {".ico", "image/x-icon"},
      {".webp", "image/webp"},
      {".woff", "font/woff"},
      {".woff2", "font/woff2"},
      {".ttf", "font/ttf"},
      {".txt", "text/plain; charset=utf-8"},
      {".md", "text/markdown; charset=utf-8"},
      {".wasm", "application/wasm"},
      {".csv", "text/csv; charset=utf-8"},
  };
  const std::string ext = fs::path(path).extension().string();
  auto it = kTypes.find(ext);
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

StaticFiles::StaticFiles(const std::string& root) {
  std::error_code ec;
  if (root.empty()) return;
  fs::path p = fs::canonical(root, ec);
  if (!ec && fs::is_directory(p, ec)) root_ = p.string();
}

namespace {

// Files up to this size are answered from memory (and may be compressed);
// larger ones are read piece by piece as they are sent.
constexpr uint64_t kWholeFileBytes = 256 << 10;
constexpr size_t kPieceBytes = 64 << 10;

// A name the folder does not publish: "", ".", ".." and every dotfile or
// dot-folder (.git, .env, .gitignore), and names with NUL or a backslash.
bool Unpublished(const std::string& seg) {
  return seg.empty() || seg[0] == '.' ||
         seg.find_first_of(std::string("\\\0", 2)) != std::string::npos;
}

struct OpenFile {
  explicit OpenFile(int f) : fd(f) {}
  ~OpenFile() { ::close(fd); }
  OpenFile(const OpenFile&) = delete;
  OpenFile& operator=(const OpenFile&) = delete;
  const int fd;
};

}  // namespace

api::ApiResponse StaticFiles::Serve(const api::ApiRequest& req) const {
  const auto not_found = [&] {
    return api::Problem(404, "no resource at " + req.path);
  };
  if (root_.empty() || req.path.empty() || req.path[0] != '/')
    return not_found();
  std::string rel = req.path == "/" ? "index.html" : req.path.substr(1);
  if (rel.back() == '/') return not_found();
  std::stringstream segments(rel);
  for (std::string seg; std::getline(segments, seg, '/');) {
    if (Unpublished(seg)) return not_found();
  }
  std::error_code ec;
  const fs::path file = fs::canonical(fs::path(root_) / rel, ec);
  if (ec) return not_found();
  const std::string f = file.string();
  if (f.compare(0, root_.size() + 1, root_ + "/") != 0)
    return not_found();  // a link out
  // A link inside may lead to a dotfile: the resolved path is checked too.
  std::stringstream resolved(f.substr(root_.size() + 1));
  for (std::string seg; std::getline(resolved, seg, '/');) {
    if (Unpublished(seg)) return not_found();
  }
  // Non-blocking: a FIFO put in the folder does not hold the thread in
  // open(); only a regular file is read.
  const int fd = ::open(f.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return not_found();
  auto open_file = std::make_shared<OpenFile>(fd);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    return not_found();  // directories: no listing
  api::ApiResponse r;
  r.content_type = MimeTypeFor(f);
  r.SetHeader("Cache-Control", "no-cache");
  r.SetHeader("X-Content-Type-Options", "nosniff");
  // The version of the file: its size and modification time.
  char etag[64];
  std::snprintf(
      etag, sizeof etag, "\"%llx-%llx\"",
      static_cast<unsigned long long>(st.st_size),
      static_cast<unsigned long long>(st.st_mtim.tv_sec) * 1000000000ull +
          static_cast<unsigned long long>(st.st_mtim.tv_nsec));
  r.SetHeader("ETag", etag);
  if (std::optional<api::ApiResponse> not_modified =
          api::NotModified(req, etag))
    return *not_modified;
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  if (size <= kWholeFileBytes) {
    r.body.resize(size);
    size_t got = 0;
    while (got < size) {
      const ssize_t n =
          ::pread(fd, r.body.data() + got, size - got, static_cast<off_t>(got));
      if (n <= 0) return not_found();  // it shrank or went away
      got += static_cast<size_t>(n);
    }
    return r;
  }
  r.sized_length = size;
  r.sized = [open_file](uint64_t offset, uint64_t length,
                        const api::ChunkSink& sink) {
    std::vector<char> piece(std::min<uint64_t>(length, kPieceBytes));
    const ssize_t n = ::pread(open_file->fd, piece.data(), piece.size(),
                              static_cast<off_t>(offset));
    if (n <= 0) return false;  // truncated while being sent
    return sink(std::string_view(piece.data(), static_cast<size_t>(n)));
  };
  return r;
}

}  // namespace platoonlab::http
