// The one writer of Prometheus text (exposition format 0.0.4) for GET
// /metrics: the HTTP layer's, the service's and the executors' lines.
#ifndef PLATOONLAB_STUDY_PROMETHEUS_TEXT_H_
#define PLATOONLAB_STUDY_PROMETHEUS_TEXT_H_

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace platoonlab::study {

// Escapes a label value (backslash, double quote, newline).
std::string PrometheusLabel(std::string_view value);

class PrometheusText {
 public:
  using Labels =
      std::initializer_list<std::pair<std::string_view, std::string_view>>;

  // "# HELP name help" and "# TYPE name type" (counter, gauge, histogram).
  PrometheusText& Family(std::string_view name, std::string_view help,
                         std::string_view type);
  // One sample: name{labels} value (integers exactly, others %.10g).
  PrometheusText& Sample(std::string_view name, Labels labels, double value);
  PrometheusText& Sample(std::string_view name, double value) {
    return Sample(name, {}, value);
  }
  // A family of one sample.
  PrometheusText& Metric(std::string_view name, std::string_view help,
                         std::string_view type, double value) {
    return Family(name, help, type).Sample(name, value);
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_PROMETHEUS_TEXT_H_
