// The paired-statistics toolkit: normal quantiles and two-sided p values,
// means and standard errors of per-iteration series, paired differences,
// ratios of sums by the delta method, and Holm's step-down adjustment.
//
// Iteration j of every point of a study is the same platoon (docs/model.md
// section 2), so two points are compared on their per-iteration differences
// over the iterations both have (index 0..min(N_a, N_b)-1), with normal
// intervals. The claims (study/claims.h), the compare endpoint and
// `platoonlab sensitivity` use it; nothing here knows a claim or a point.
#ifndef PLATOONLAB_STUDY_PAIRED_STATS_H_
#define PLATOONLAB_STUDY_PAIRED_STATS_H_

#include <cstddef>
#include <vector>

namespace platoonlab::study::paired {

// The standard normal's 0.975 quantile: two-sided 95 % intervals.
inline constexpr double kZ95 = 1.959963984540054;

using Series = std::vector<double>;

// The standard normal's quantile at p in (0, 1): Acklam's rational
// approximation refined by one Halley step on erfc (relative error ~1e-15).
double NormalQuantile(double p);

// Two-sided p value of estimate / se under the normal; se <= 0 gives 1 for a
// zero estimate and 0 otherwise.
double TwoSidedP(double estimate, double se);

// Mean of s (0 when empty), summed in order.
double Mean(const Series& s);

// Standard error of the mean of s from the sample variance (0 below two
// values).
double StdErr(const Series& s);

// An estimate with its standard error over n paired iterations; `defined`
// false when it cannot be estimated (no iterations, a ratio without a
// denominator).
struct Estimate {
  double estimate = 0;
  double se = 0;
  int n = 0;
  bool defined = true;
};

// Mean of the paired differences a_j - b_j over the iterations both have,
// times `scale` (estimate and standard error).
Estimate PairedDifference(const Series& a, const Series& b, double scale = 1.0);

// Mean of s minus a constant: a one-sample comparison.
Estimate OneSample(const Series& s, double offset);

// A ratio of sums R = sum(num) / sum(den) over the first n iterations, with
// its influence function per iteration, (num_j - R den_j) / mean(den): the
// delta method's linearisation, whose mean's standard error is R's.
struct Ratio {
  double value = 0;
  bool defined = false;  // false when sum(den) <= 0
  Series influence;
};
Ratio RatioOfSums(const Series& num, const Series& den, size_t n);

// Difference of two ratios of the same iterations (paired, delta method):
// estimate ra - rb, standard error of the influence differences.
Estimate RatioDifference(const Ratio& ra, const Ratio& rb, size_t n);

// A normal interval estimate -/+ z se.
struct Interval {
  double lo = 0;
  double hi = 0;
};
Interval NormalInterval(double estimate, double se, double z = kZ95);

// Holm's step-down at family level alpha: for the defined p values, the one
// with the k-th smallest p (k = 0..m-1, ties in input order) gets the
// two-sided critical value at level alpha / (m - k). Undefined entries
// (defined[i] false) get 0 and do not count in m.
std::vector<double> HolmCriticalValues(const std::vector<double>& p,
                                       const std::vector<bool>& defined,
                                       double alpha);

}  // namespace platoonlab::study::paired

#endif  // PLATOONLAB_STUDY_PAIRED_STATS_H_
