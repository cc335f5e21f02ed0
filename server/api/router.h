// Method + path pattern -> handler, on the service's own request types. Unknown
// paths get 404 and known paths with another method 405 (with Allow), both as
// problem+json; routes marked `auth` go through the authenticator first; every
// exception a handler lets out becomes a 500 problem. GET answers get a strong
// ETag and honour If-None-Match with 304.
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

  // `route_name` receives the matched pattern ("unmatched" otherwise).
  ApiResponse Dispatch(ApiRequest& req, std::string* route_name) const;

 private:
  struct Compiled {
    Route route;
    std::vector<std::string>
        segments;  // "{...}" matches any one non-empty segment
  };
  static bool Match(const Compiled& c, const std::vector<std::string>& path,
                    std::vector<std::string>* captures);
  std::vector<Compiled> routes_;
  Authenticator auth_;
  Handler fallback_;
};

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_ROUTER_H_
