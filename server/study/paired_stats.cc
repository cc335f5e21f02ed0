#include "study/paired_stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace platoonlab::study::paired {

double NormalQuantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                             -2.759285104469687e+02, 1.383577518672690e+02,
                             -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                             -1.556989798598866e+02, 6.680131188771972e+01,
                             -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                             -2.400758277161838e+00, -2.549732539343734e+00,
                             4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                             2.445134137142996e+00, 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - 0.02425) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) *
        q / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

double TwoSidedP(double estimate, double se) {
  if (se <= 0) return estimate == 0 ? 1.0 : 0.0;
  return std::erfc(std::fabs(estimate / se) / std::sqrt(2.0));
}

double Mean(const Series& s) {
  return s.empty() ? 0.0 : std::accumulate(s.begin(), s.end(), 0.0) / s.size();
}

double StdErr(const Series& s) {
  if (s.size() < 2) return 0.0;
  const double m = Mean(s);
  double ss = 0;
  for (double v : s) ss += (v - m) * (v - m);
  return std::sqrt(ss / (s.size() - 1) / s.size());
}

Estimate PairedDifference(const Series& a, const Series& b, double scale) {
  const size_t n = std::min(a.size(), b.size());
  Series d(n);
  for (size_t j = 0; j < n; ++j) d[j] = a[j] - b[j];
  Estimate e;
  e.n = static_cast<int>(n);
  e.estimate = Mean(d) * scale;
  e.se = StdErr(d) * scale;
  e.defined = n > 0;
  return e;
}

Estimate OneSample(const Series& s, double offset) {
  Estimate e;
  e.n = static_cast<int>(s.size());
  e.estimate = Mean(s) - offset;
  e.se = StdErr(s);
  e.defined = !s.empty();
  return e;
}

Ratio RatioOfSums(const Series& num, const Series& den, size_t n) {
  Ratio r;
  n = std::min({n, num.size(), den.size()});
  double e = 0, k = 0;
  for (size_t j = 0; j < n; ++j) {
    e += num[j];
    k += den[j];
  }
  if (k <= 0) return r;
  r.defined = true;
  r.value = e / k;
  const double mean_k = k / n;
  r.influence.resize(n);
  for (size_t j = 0; j < n; ++j)
    r.influence[j] = (num[j] - r.value * den[j]) / mean_k;
  return r;
}

Estimate RatioDifference(const Ratio& ra, const Ratio& rb, size_t n) {
  Estimate e;
  e.n = static_cast<int>(n);
  e.defined = ra.defined && rb.defined;
  if (!e.defined) return e;
  n = std::min({n, ra.influence.size(), rb.influence.size()});
  Series d(n);
  for (size_t j = 0; j < n; ++j) d[j] = ra.influence[j] - rb.influence[j];
  e.estimate = ra.value - rb.value;
  e.se = StdErr(d);
  return e;
}

Interval NormalInterval(double estimate, double se, double z) {
  return Interval{estimate - z * se, estimate + z * se};
}

std::vector<double> HolmCriticalValues(const std::vector<double>& p,
                                       const std::vector<bool>& defined,
                                       double alpha) {
  std::vector<double> z(p.size(), 0.0);
  std::vector<size_t> order;
  for (size_t i = 0; i < p.size(); ++i) {
    if (i < defined.size() && defined[i]) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t x, size_t y) { return p[x] < p[y]; });
  const size_t m = order.size();
  for (size_t k = 0; k < m; ++k) {
    const double level = alpha / (m - k);
    z[order[k]] = NormalQuantile(1 - level / 2);
  }
  return z;
}

}  // namespace platoonlab::study::paired
