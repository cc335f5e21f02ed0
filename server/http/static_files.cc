#include "http/static_files.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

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

api::ApiResponse StaticFiles::Serve(const api::ApiRequest& req) const {
  const auto not_found = [&] {
    return api::Problem(404, "no resource at " + req.path);
  };
  if (root_.empty() || req.path.empty() || req.path[0] != '/')
    return not_found();
  std::string rel = req.path == "/" ? "index.html" : req.path.substr(1);
  // Every segment must be an ordinary name: no "", ".", ".." and no NUL or
  // backslash.
  std::stringstream segments(rel);
  for (std::string seg; std::getline(segments, seg, '/');) {
    if (seg.empty() || seg == "." || seg == ".." ||
        seg.find_first_of(std::string("\\\0", 2)) != std::string::npos) {
      return not_found();
    }
  }
  if (rel.back() == '/') return not_found();
  std::error_code ec;
  const fs::path file = fs::canonical(fs::path(root_) / rel, ec);
  if (ec) return not_found();
  const std::string f = file.string();
  if (f.compare(0, root_.size() + 1, root_ + "/") != 0)
    return not_found();  // a link out
  if (!fs::is_regular_file(file, ec))
    return not_found();  // directories: no listing
  std::ifstream in(file, std::ios::binary);
  if (!in) return not_found();
  api::ApiResponse r;
  r.body.assign(std::istreambuf_iterator<char>(in),
                std::istreambuf_iterator<char>());
  r.content_type = MimeTypeFor(f);
  r.SetHeader("Cache-Control", "no-cache");
  r.SetHeader("X-Content-Type-Options", "nosniff");
  return r;
}

}  // namespace platoonlab::http
