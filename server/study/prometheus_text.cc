#include "study/prometheus_text.h"

#include <cmath>
#include <cstdio>

namespace platoonlab::study {

std::string PrometheusLabel(std::string_view v) {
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

PrometheusText& PrometheusText::Family(std::string_view name,
                                       std::string_view help,
                                       std::string_view type) {
  out_ += "# HELP ";
  out_ += name;
  out_ += ' ';
  out_ += help;
  out_ += "\n# TYPE ";
  out_ += name;
  out_ += ' ';
  out_ += type;
  out_ += '\n';
  return *this;
}

PrometheusText& PrometheusText::Sample(std::string_view name, Labels labels,
                                       double value) {
  out_ += name;
  if (labels.size() > 0) {
    out_ += '{';
    bool first = true;
    for (const auto& [key, v] : labels) {
      if (!first) out_ += ',';
      first = false;
      out_ += key;
      out_ += "=\"";
      out_ += PrometheusLabel(v);
      out_ += '"';
    }
    out_ += '}';
  }
  char buf[64];
  if (std::isfinite(value) && value == std::floor(value) &&
      std::fabs(value) < 9.007199254740992e15) {
    std::snprintf(buf, sizeof buf, " %lld\n", static_cast<long long>(value));
  } else {
    std::snprintf(buf, sizeof buf, " %.10g\n", value);
  }
  out_ += buf;
  return *this;
}

}  // namespace platoonlab::study
