// Counters of the HTTP layer for GET /metrics (Prometheus text format 0.0.4).
#ifndef PLATOONLAB_HTTP_METRICS_H_
#define PLATOONLAB_HTTP_METRICS_H_

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace platoonlab::http {

class HttpMetrics {
 public:
  // Upper bounds of the latency histogram [s].
  static constexpr std::array<double, 12> kBuckets = {
      0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
      0.05,   0.1,   0.25,   0.5,   1.0,  5.0};

  void Observe(const std::string& route, const std::string& method, int status,
               double seconds);
  // The HTTP part of /metrics.
  std::string Text() const;

 private:
  struct Histogram {
    std::array<uint64_t, kBuckets.size()> counts{};
    uint64_t count = 0;
    double sum = 0;
  };
  mutable std::mutex mu_;
  std::map<std::tuple<std::string, std::string, int>, uint64_t>
      requests_;                              // mu_
  std::map<std::string, Histogram> latency_;  // mu_
};

// Escapes a Prometheus label value.
std::string LabelValue(const std::string& v);

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_METRICS_H_
