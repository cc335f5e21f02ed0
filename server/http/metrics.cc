#include "http/metrics.h"

#include <cstdio>

namespace platoonlab::http {

std::string LabelValue(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

void HttpMetrics::Observe(const std::string& route, const std::string& method,
                          int status, double seconds) {
  std::lock_guard<std::mutex> lock(mu_);
  ++requests_[{route, method, status}];
  Histogram& h = latency_[route];
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.counts[i];
  }
  ++h.count;
  h.sum += seconds;
}

std::string HttpMetrics::Text() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::string out =
      "# HELP platoonlab_http_requests_total HTTP requests by route, method "
      "and status.\n"
      "# TYPE platoonlab_http_requests_total counter\n";
  char buf[512];
  for (const auto& [key, n] : requests_) {
    const auto& [route, method, status] = key;
    std::snprintf(buf, sizeof buf,
                  "platoonlab_http_requests_total{route=\"%s\",method=\"%s\","
                  "status=\"%d\"} %llu\n",
                  LabelValue(route).c_str(), LabelValue(method).c_str(), status,
                  static_cast<unsigned long long>(n));
    out += buf;
  }
  out +=
      "# HELP platoonlab_http_request_duration_seconds Time from the request's "
      "headers to its "
      "answer.\n"
      "# TYPE platoonlab_http_request_duration_seconds histogram\n";
  for (const auto& [route, h] : latency_) {
    const std::string r = LabelValue(route);
    for (size_t i = 0; i < kBuckets.size(); ++i) {
      std::snprintf(buf, sizeof buf,
                    "platoonlab_http_request_duration_seconds_bucket{route=\"%"
                    "s\",le=\"%g\"} %llu\n",
                    r.c_str(), kBuckets[i],
                    static_cast<unsigned long long>(h.counts[i]));
      out += buf;
    }
    std::snprintf(
        buf, sizeof buf,
        "platoonlab_http_request_duration_seconds_bucket{route=\"%s\",le=\"+"
        "Inf\"} %llu\n"
        "platoonlab_http_request_duration_seconds_sum{route=\"%s\"} %.6f\n"
        "platoonlab_http_request_duration_seconds_count{route=\"%s\"} %llu\n",
        r.c_str(), static_cast<unsigned long long>(h.count), r.c_str(), h.sum,
        r.c_str(), static_cast<unsigned long long>(h.count));
    out += buf;
  }
  return out;
}

}  // namespace platoonlab::http
