// The dashboard folder served at / (index.html at /): regular files below the
// root only - no directory listings, no way out with "..", MIME types by
// extension (.js/.mjs as text/javascript).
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
