// The service's own request and response types: handlers take and return these,
// so they run without sockets (tests call them directly); server/http/ converts
// to and from cpp-httplib.
#ifndef PLATOONLAB_API_HTTP_TYPES_H_
#define PLATOONLAB_API_HTTP_TYPES_H_

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace platoonlab::api {

// Who is asking (resolved from the bearer token, or the local user with auth
// off).
struct Principal {
  std::string user;
  bool admin = false;
};

struct ApiRequest {
  std::string method;       // "GET", ...
  std::string path;         // decoded, without the query
  std::string remote_addr;  // from the socket, never from a header
  std::multimap<std::string, std::string> query;
  std::map<std::string, std::string> headers;  // names lower-cased
  std::string body;
  std::vector<std::string> path_params;  // captures of the route pattern
  Principal principal;  // set by the router after authentication

  std::optional<std::string> Header(const std::string& lower_name) const {
    auto it = headers.find(lower_name);
    if (it == headers.end()) return std::nullopt;
    return it->second;
  }
  std::optional<std::string> Query(const std::string& name) const {
    auto it = query.find(name);
    if (it == query.end()) return std::nullopt;
    return it->second;
  }
};

// Writes a piece of a streamed body; false when the client has gone.
using ChunkSink = std::function<bool(std::string_view)>;

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  // When set, the body is produced piece by piece (CSV); `body` is ignored.
  std::function<bool(const ChunkSink&)> stream;
  // When set (size > 0), the body is `sized_length` bytes read on demand
  // from any offset (a static file): the server answers a byte range from it
  // without holding the body; `body` and `stream` are ignored.
  uint64_t sized_length = 0;
  std::function<bool(uint64_t offset, uint64_t length, const ChunkSink&)> sized;

  void SetHeader(std::string name, std::string value) {
    headers.emplace_back(std::move(name), std::move(value));
  }
};

// The 304 for a request whose If-None-Match names `etag` (alone, in a list
// or as W/"...") or is "*"; nothing when the body must be sent.
inline std::optional<ApiResponse> NotModified(const ApiRequest& req,
                                              const std::string& etag) {
  std::optional<std::string> inm = req.Header("if-none-match");
  if (!inm || (*inm != "*" && inm->find(etag) == std::string::npos))
    return std::nullopt;
  ApiResponse not_modified;
  not_modified.status = 304;
  not_modified.content_type.clear();
  not_modified.SetHeader("ETag", etag);
  return not_modified;
}

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_HTTP_TYPES_H_
