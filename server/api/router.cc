#include "api/router.h"

#include <atomic>
#include <cstdio>
#include <exception>
#include <random>

#include "api/problem.h"
#include "api/summary_cache.h"
#include "api/summary_json.h"

namespace platoonlab::api {

namespace {

std::vector<std::string> Segments(const std::string& path) {
  std::vector<std::string> out;
  size_t start = 1;  // after the leading '/'
  while (start <= path.size()) {
    const size_t end = path.find('/', start);
    out.push_back(
        path.substr(start, end == std::string::npos ? end : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

}  // namespace

std::string NewRequestId() {
  static const unsigned prefix = std::random_device{}();
  static std::atomic<unsigned long long> counter{0};
  char buf[48];
  std::snprintf(buf, sizeof buf, "%08x-%llu", prefix, ++counter);
  return buf;
}

ApiResponse Router::Dispatch(ApiRequest& req, std::string* route_name) const {
  const std::string id = NewRequestId();
  ApiResponse res = DispatchRoute(req, route_name);
  if (res.status == 500) {
    // The detail may hold SQL, paths or library messages: the log keeps it.
    std::string detail = res.body;
    Json j = Json::parse(res.body, nullptr, false);
    if (j.is_object() && j.contains("detail") && j["detail"].is_string())
      detail = j["detail"].get<std::string>();
    if (detail.size() > 1000) detail = detail.substr(0, 1000) + "...";
    if (error_log_) {
      error_log_("request " + id + " " + req.method + " " +
                 req.path.substr(0, 200) + ": " + std::to_string(res.status) +
                 " " + detail);
    }
    res.stream = nullptr;
    res.content_type = kProblemContentType;
    res.body = ProblemBody(
        res.status,
        "internal error; the server's log has the details under request id " +
            id,
        {}, id);
  }
  res.SetHeader("X-Request-Id", id);
  return res;
}

void Router::Add(Route route) {
  std::vector<std::string> segments = Segments(route.pattern);
  routes_.push_back({std::move(route), std::move(segments)});
}

bool Router::Match(const Compiled& c, const std::vector<std::string>& path,
                   std::vector<std::string>* captures) {
  if (path.size() != c.segments.size()) return false;
  captures->clear();
  for (size_t i = 0; i < path.size(); ++i) {
    const std::string& want = c.segments[i];
    if (!want.empty() && want.front() == '{') {
      if (path[i].empty()) return false;
      captures->push_back(path[i]);
    } else if (want != path[i]) {
      return false;
    }
  }
  return true;
}

ApiResponse Router::DispatchRoute(ApiRequest& req,
                                  std::string* route_name) const {
  *route_name = "unmatched";
  const std::string method = req.method == "HEAD" ? "GET" : req.method;
  const Compiled* found = nullptr;
  std::vector<std::string> captures, match;
  std::string allow;
  const std::vector<std::string> path = req.path.empty() || req.path[0] != '/'
                                            ? std::vector<std::string>{}
                                            : Segments(req.path);
  for (const Compiled& c : routes_) {
    if (!Match(c, path, &captures)) continue;
    if (c.route.method == method) {
      found = &c;
      match = captures;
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
        res = Problem(405, req.method + " is not allowed on " + req.path +
                               "; allowed: " + allow);
        res.SetHeader("Allow", allow);
        return res;
      }
      if (fallback_ && method == "GET" && req.path.rfind("/api/", 0) != 0) {
        *route_name = "static";
        return fallback_(req);
      }
      return Problem(
          404, "no resource at " + req.path + " (the API is under /api/v1)");
    }
    *route_name = found->route.pattern;
    req.path_params = std::move(match);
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
    if (std::optional<ApiResponse> not_modified = NotModified(req, etag))
      return *not_modified;
  }
  return res;
}

}  // namespace platoonlab::api
