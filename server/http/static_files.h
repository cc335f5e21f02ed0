// The dashboard folder served at / (index.html at /): regular files below the
// root only - no directory listings, no dotfiles or dot-folders, no way out
// with ".." or a link, MIME types by extension (.js/.mjs as text/javascript),
// an ETag from the file's size and modification time. A file above 256 KiB is
// read piece by piece as it is sent (bounded memory whatever its size).
#ifndef PLATOONLAB_HTTP_STATIC_FILES_H_
#define PLATOONLAB_HTTP_STATIC_FILES_H_

#include <string>

#include "api/http_types.h"

namespace platoonlab::http {

class StaticFiles {
 public:
  // `root` empty: nothing is served (every path is 404).
  explicit StaticFiles(const std::string& root);
  bool enabled() const { return !root_.empty(); }
  const std::string& root() const { return root_; }

  api::ApiResponse Serve(const api::ApiRequest& req) const;

 private:
  std::string root_;  // canonical, no trailing slash
};

// "text/javascript; charset=utf-8" for "app.js"; application/octet-stream when
// unknown.
std::string MimeTypeFor(const std::string& path);

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_STATIC_FILES_H_
