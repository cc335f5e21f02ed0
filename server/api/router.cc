#include "api/router.h"

#include <exception>

#include "api/problem.h"
#include "api/summary_cache.h"

namespace platoonlab::api {

void Router::Add(Route route) {
  // "{name}" captures one path segment.
  const std::string re = std::regex_replace(route.pattern, std::regex(R"(\{[a-z_]+\})"),
                                            "([^/]+)");
  routes_.push_back({std::move(route), std::regex(re)});
}

ApiResponse Router::Dispatch(ApiRequest& req, std::string* route_name) const {
  *route_name = "unmatched";
  const std::string method = req.method == "HEAD" ? "GET" : req.method;
  const Compiled* found = nullptr;
  std::smatch match;
  std::string allow;
  for (const Compiled& c : routes_) {
    std::smatch m;
    if (!std::regex_match(req.path, m, c.re)) continue;
    if (c.route.method == method) {
      found = &c;
      match = m;
      break;
    }
    if (allow.find(c.route.method) == std::string::npos) {
      allow += (allow.empty() ? "" : ", ") + c.route.method;
    }
  }
  ApiResponse res;
  try {
    if (!found) {
      if (!allow.empty()) {
        *route_name = "method_not_allowed";
        res = Problem(405, req.method + " is not allowed on " + req.path + "; allowed: " + allow);
        res.SetHeader("Allow", allow);
        return res;
      }
      if (fallback_ && method == "GET" && req.path.rfind("/api/", 0) != 0) {
        *route_name = "static";
        return fallback_(req);
      }
      return Problem(404, "no resource at " + req.path + " (the API is under /api/v1)");
    }
    *route_name = found->route.pattern;
    req.path_params.clear();
    for (size_t i = 1; i < match.size(); ++i) req.path_params.push_back(match[i].str());
    if (found->route.auth && auth_) {
      if (std::optional<ApiResponse> denied = auth_(req)) return *denied;
    }
    res = found->route.handler(req);
  } catch (const std::exception& e) {
    return Problem(500, std::string("internal error: ") + e.what());
  } catch (...) {
    return Problem(500, "internal error");
  }
  if (method == "GET" && res.status == 200 && !res.stream) {
    std::string etag;
    for (const auto& [k, v] : res.headers) {
      if (k == "ETag") etag = v;
    }
    if (etag.empty()) {
      etag = BodyEtag(res.body);
      res.SetHeader("ETag", etag);
    }
    std::optional<std::string> inm = req.Header("if-none-match");
    if (inm && (*inm == etag || *inm == "*" || inm->find(etag) != std::string::npos)) {
      ApiResponse not_modified;
      not_modified.status = 304;
      not_modified.content_type.clear();
      not_modified.SetHeader("ETag", etag);
      return not_modified;
    }
  }
  return res;
}

}  // namespace platoonlab::api
