// The paired-statistics toolkit (study/paired_stats.h) on series whose
// answers follow from the definitions.
#include "study/paired_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace platoonlab::study::paired {
namespace {

TEST(PairedStatsTest, NormalQuantileInvertsTheNormalCdf) {
  EXPECT_NEAR(NormalQuantile(0.975), kZ95, 1e-13);
  EXPECT_DOUBLE_EQ(NormalQuantile(0.5), 0.0);
  // Every region of the approximation (lower tail, centre, upper tail).
  for (double p :
       {1e-12, 1e-6, 0.001, 0.02, 0.1, 0.3, 0.7, 0.9, 0.99, 0.999, 1 - 1e-9}) {
    const double x = NormalQuantile(p);
    const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
    EXPECT_NEAR(cdf / p, 1.0, 1e-12) << p;
    // Symmetry where 1 - p is exact enough (1 - 1e-12 is 1e-12 to 1e-4).
    if (p >= 1e-6 && p <= 1 - 1e-6) {
      EXPECT_NEAR(NormalQuantile(1 - p), -x, 1e-9 * std::max(1.0, std::fabs(x)))
          << p;
    }
  }
}

TEST(PairedStatsTest, TwoSidedPIsTheNormalTail) {
  EXPECT_NEAR(TwoSidedP(kZ95, 1.0), 0.05, 1e-14);
  EXPECT_NEAR(TwoSidedP(-2 * kZ95, 2.0), 0.05, 1e-14);
  EXPECT_DOUBLE_EQ(TwoSidedP(0.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(TwoSidedP(0.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(TwoSidedP(0.3, 0.0), 0.0);
}

TEST(PairedStatsTest, MeanAndStandardError) {
  EXPECT_DOUBLE_EQ(Mean({}), 0.0);
  EXPECT_DOUBLE_EQ(StdErr({5.0}), 0.0);
  const Series s = {2, 0, 2, 0};
  EXPECT_DOUBLE_EQ(Mean(s), 1.0);
  // Sample variance 4/3, over n = 4.
  EXPECT_NEAR(StdErr(s), std::sqrt(4.0 / 3.0 / 4.0), 1e-15);
}

TEST(PairedStatsTest, PairedDifferenceRemovesWhatThePairsShare) {
  // b_j = a_j - 1 plus a little noise: the pairs share a large common part,
  // so the paired standard error is far below the unpaired one.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> big(0, 10), small(0, 0.1);
  Series a, b;
  for (int j = 0; j < 500; ++j) {
    const double common = big(rng);
    a.push_back(common + 1);
    b.push_back(common + small(rng));
  }
  const Estimate e = PairedDifference(a, b);
  EXPECT_TRUE(e.defined);
  EXPECT_EQ(e.n, 500);
  EXPECT_NEAR(e.estimate, 1.0, 5 * e.se);
  const double unpaired =
      std::sqrt(StdErr(a) * StdErr(a) + StdErr(b) * StdErr(b));
  EXPECT_LT(e.se, unpaired / 20);
  // Scaled, and over the iterations both have.
  const Estimate half = PairedDifference({4, 6, 8}, {2, 2}, 0.5);
  EXPECT_EQ(half.n, 2);
  EXPECT_DOUBLE_EQ(half.estimate, 0.5 * (2 + 4) / 2);
  EXPECT_DOUBLE_EQ(half.se, 0.5 * StdErr({2, 4}));
  EXPECT_FALSE(PairedDifference({}, {1, 2}).defined);
}

TEST(PairedStatsTest, OneSampleIsTheMeanMinusTheOffset) {
  const Estimate e = OneSample({1, 2, 3, 6}, 2.5);
  EXPECT_DOUBLE_EQ(e.estimate, 0.5);
  EXPECT_DOUBLE_EQ(e.se, StdErr({1, 2, 3, 6}));
  EXPECT_EQ(e.n, 4);
  EXPECT_FALSE(OneSample({}, 0).defined);
}

TEST(PairedStatsTest, RatioOfSumsAndItsDeltaMethodError) {
  const Series num = {10, 0, 30, 0, 20}, den = {1, 0, 2, 0, 1};
  const Ratio r = RatioOfSums(num, den, num.size());
  ASSERT_TRUE(r.defined);
  EXPECT_DOUBLE_EQ(r.value, 60.0 / 4.0);
  ASSERT_EQ(r.influence.size(), 5u);
  // The linearisation has mean zero around the ratio.
  EXPECT_NEAR(Mean(r.influence), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.influence[0], (10 - 15.0 * 1) / (4.0 / 5));
  EXPECT_FALSE(RatioOfSums({1, 2}, {0, 0}, 2).defined);
  // The first n iterations only.
  EXPECT_DOUBLE_EQ(RatioOfSums(num, den, 1).value, 10.0);

  // The delta method's standard error against the spread of the ratio over
  // many independent samples of the same population.
  std::mt19937_64 rng(11);
  std::poisson_distribution<int> crashes(0.8);
  std::exponential_distribution<double> energy(0.1);
  auto sample = [&](Series* e, Series* k) {
    e->clear();
    k->clear();
    for (int j = 0; j < 400; ++j) {
      const int c = crashes(rng);
      double sum = 0;
      for (int i = 0; i < c; ++i) sum += energy(rng);
      e->push_back(sum);
      k->push_back(c);
    }
  };
  Series e, k, values;
  double se_sum = 0;
  for (int rep = 0; rep < 300; ++rep) {
    sample(&e, &k);
    const Ratio ratio = RatioOfSums(e, k, e.size());
    values.push_back(ratio.value);
    se_sum += StdErr(ratio.influence);
  }
  const double spread = StdErr(values) * std::sqrt(values.size());
  EXPECT_NEAR(se_sum / 300, spread, 0.15 * spread);
}

TEST(PairedStatsTest, RatioDifferenceIsPaired) {
  const Series e = {5, 0, 7, 3}, k = {1, 0, 1, 1};
  const Ratio a = RatioOfSums(e, k, 4);
  const Estimate same = RatioDifference(a, a, 4);
  EXPECT_TRUE(same.defined);
  EXPECT_DOUBLE_EQ(same.estimate, 0.0);
  EXPECT_DOUBLE_EQ(same.se, 0.0);
  const Series e2 = {6, 0, 8, 4};  // one more per crash
  const Estimate more = RatioDifference(RatioOfSums(e2, k, 4), a, 4);
  EXPECT_DOUBLE_EQ(more.estimate, 1.0);
  EXPECT_NEAR(more.se, 0.0, 1e-15);
  EXPECT_FALSE(RatioDifference(a, RatioOfSums(e, {0, 0, 0, 0}, 4), 4).defined);
}

TEST(PairedStatsTest, HolmStepsDownOverTheDefinedOnes) {
  const std::vector<double> p = {0.04, 0.001, 0.5, 0.01};
  const std::vector<bool> defined = {true, true, false, true};
  const std::vector<double> z = HolmCriticalValues(p, defined, 0.05);
  ASSERT_EQ(z.size(), 4u);
  // m = 3: smallest p at alpha/3, then alpha/2, then alpha.
  EXPECT_DOUBLE_EQ(z[1], NormalQuantile(1 - 0.05 / 3 / 2));
  EXPECT_DOUBLE_EQ(z[3], NormalQuantile(1 - 0.05 / 2 / 2));
  EXPECT_DOUBLE_EQ(z[0], NormalQuantile(1 - 0.05 / 2));
  EXPECT_NEAR(z[0], kZ95, 1e-13);
  EXPECT_DOUBLE_EQ(z[2], 0.0);
  EXPECT_GT(z[1], z[3]);
  // Ties keep their input order.
  const std::vector<double> t =
      HolmCriticalValues({0.2, 0.2}, {true, true}, 0.1);
  EXPECT_GT(t[0], t[1]);
}

TEST(PairedStatsTest, NormalIntervalIsSymmetric) {
  const Interval ci = NormalInterval(1.0, 0.5);
  EXPECT_DOUBLE_EQ(ci.lo, 1.0 - kZ95 * 0.5);
  EXPECT_DOUBLE_EQ(ci.hi, 1.0 + kZ95 * 0.5);
}

}  // namespace
}  // namespace platoonlab::study::paired
