// The router's path matching (api/router) over the service's real route
// table (Handlers::Register), on an arbitrary method and path. Every route
// needing a token goes through the authenticator, which here records what was
// matched instead of looking the token up. Besides not crashing: a match
// rebuilds the path from its pattern and captures exactly, a capture is one
// non-empty segment, 405 comes with Allow, static files only for GET/HEAD
// outside /api/, anything else 404.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "api/handlers.h"
#include "api/router.h"
#include "fuzz_check.h"

using namespace platoonlab;

namespace {

struct Seen {
  bool called = false;
  std::vector<std::string> params;
};

std::string Rebuild(const std::string& pattern,
                    const std::vector<std::string>& params) {
  std::string out;
  size_t next = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] == '{') {
      const size_t close = pattern.find('}', i);
      FUZZ_CHECK(close != std::string::npos && next < params.size());
      out += params[next++];
      i = close;
    } else {
      out += pattern[i];
    }
  }
  FUZZ_CHECK(next == params.size());
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* kMethods[] = {"GET", "HEAD", "POST", "DELETE", "PUT"};
  api::ApiRequest req;
  const uint8_t m = data[0];
  const std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
  if (m < 5 * 48) {
    req.method = kMethods[m % 5];
    req.path = rest;
  } else {  // the method is the text before the first space
    const size_t sp = rest.find(' ');
    req.method = rest.substr(0, sp);
    req.path = sp == std::string::npos ? "" : rest.substr(sp + 1);
  }
  const bool get = req.method == "GET" || req.method == "HEAD";
  // The three routes without a token would run their real handlers, which
  // need a running service: they are matched by the same code as the rest.
  if (get && (req.path == "/healthz" || req.path == "/metrics" ||
              req.path == "/api/v1/openapi.json")) {
    return 0;
  }

  static api::Handlers* handlers =
      new api::Handlers(nullptr, nullptr, nullptr, api::ApiOptions{});
  api::Router router;
  handlers->Register(&router);
  Seen seen, fallback;
  router.SetAuthenticator([&](api::ApiRequest& r) {
    seen.called = true;
    seen.params = r.path_params;
    api::ApiResponse denied;
    denied.status = 299;
    return std::optional<api::ApiResponse>(denied);
  });
  router.SetFallback([&](api::ApiRequest&) {
    fallback.called = true;
    api::ApiResponse res;
    res.body = "static";
    return res;
  });

  std::string route;
  api::ApiResponse res = router.Dispatch(req, &route);
  if (route == "static") {
    FUZZ_CHECK(fallback.called && !seen.called);
    FUZZ_CHECK(get && req.path.rfind("/api/", 0) != 0);
    FUZZ_CHECK(res.status == 200 || res.status == 304);
  } else if (route == "method_not_allowed") {
    FUZZ_CHECK(res.status == 405 && !seen.called && !fallback.called);
    bool allow = false;
    for (const auto& [k, v] : res.headers)
      allow = allow || (k == "Allow" && !v.empty());
    FUZZ_CHECK(allow);
  } else if (route == "unmatched") {
    FUZZ_CHECK(res.status == 404 && !seen.called && !fallback.called);
    FUZZ_CHECK(!get || req.path.rfind("/api/", 0) == 0);
  } else {
    FUZZ_CHECK(seen.called && res.status == 299);
    FUZZ_CHECK(Rebuild(route, seen.params) == req.path);
    for (const std::string& p : seen.params) {
      FUZZ_CHECK(!p.empty() && p.find('/') == std::string::npos);
    }
  }
  return 0;
}
