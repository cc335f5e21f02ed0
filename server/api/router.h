// Method + path pattern -> handler, on the service's own request types. Unknown
// paths get 404 and known paths with another method 405 (with Allow), both as
// problem+json; routes marked `auth` go through the authenticator first; every
// exception a handler lets out becomes a 500 problem. GET answers get a strong
// ETag and honour If-None-Match with 304. Every answer carries X-Request-Id; a
// 500 never shows its internal message: that goes to the log with the id, and
// the answer carries the id (header and "request_id").
#ifndef PLATOONLAB_API_ROUTER_H_
#define PLATOONLAB_API_ROUTER_H_

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "api/http_types.h"

namespace platoonlab::api {

using Handler = std::function<ApiResponse(ApiRequest&)>;
// Fills req.principal, or returns the 401 answer.
using Authenticator = std::function<std::optional<ApiResponse>(ApiRequest&)>;
using ErrorLog = std::function<void(const std::string&)>;

// A new id for a request: unique within the process and unlikely to repeat
// across restarts ("<8 hex of the process>-<counter>").
std::string NewRequestId();

struct Route {
  std::string method;  // GET, POST, DELETE
  std::string
      pattern;  // "/api/v1/studies/{id}": the route's name in logs and metrics
  Handler handler;
  bool auth = true;
};

class Router {
 public:
  void Add(Route route);
  void SetAuthenticator(Authenticator auth) { auth_ = std::move(auth); }
  // The handler of the path when no route matches (static files); may be empty.
  void SetFallback(Handler fallback) { fallback_ = std::move(fallback); }
  // Where the internal messages of 500 answers go.
  void SetErrorLog(ErrorLog log) { error_log_ = std::move(log); }

  // `route_name` receives the matched pattern ("unmatched" otherwise).
  ApiResponse Dispatch(ApiRequest& req, std::string* route_name) const;

 private:
  struct Compiled {
    Route route;
    std::vector<std::string>
        segments;  // "{...}" matches any one non-empty segment
  };
  ApiResponse DispatchRoute(ApiRequest& req, std::string* route_name) const;
  static bool Match(const Compiled& c, const std::vector<std::string>& path,
                    std::vector<std::string>* captures);
  std::vector<Compiled> routes_;
  Authenticator auth_;
  Handler fallback_;
  ErrorLog error_log_;
};

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_ROUTER_H_
