#include "http/metrics.h"

#include <cstdio>

#include "study/prometheus_text.h"

namespace platoonlab::http {

std::string LabelValue(const std::string& v) {
  return study::PrometheusLabel(v);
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
  study::PrometheusText p;
  p.Family("platoonlab_http_requests_total",
           "HTTP requests by route, method and status.", "counter");
  for (const auto& [key, n] : requests_) {
    const auto& [route, method, status] = key;
    const std::string code = std::to_string(status);
    p.Sample("platoonlab_http_requests_total",
             {{"route", route}, {"method", method}, {"status", code}},
             static_cast<double>(n));
  }
  p.Family("platoonlab_http_request_duration_seconds",
           "Time from the request's headers to its answer.", "histogram");
  for (const auto& [route, h] : latency_) {
    for (size_t i = 0; i < kBuckets.size(); ++i) {
      char le[32];
      std::snprintf(le, sizeof le, "%g", kBuckets[i]);
      p.Sample("platoonlab_http_request_duration_seconds_bucket",
               {{"route", route}, {"le", le}},
               static_cast<double>(h.counts[i]));
    }
    p.Sample("platoonlab_http_request_duration_seconds_bucket",
             {{"route", route}, {"le", "+Inf"}}, static_cast<double>(h.count));
    p.Sample("platoonlab_http_request_duration_seconds_sum", {{"route", route}},
             h.sum);
    p.Sample("platoonlab_http_request_duration_seconds_count",
             {{"route", route}}, static_cast<double>(h.count));
  }
  return p.str();
}

}  // namespace platoonlab::http
