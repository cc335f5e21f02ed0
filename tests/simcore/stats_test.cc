// Statistics (docs/model.md section 7) and the qualitative shapes of section 9.
#include "simcore/stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "simcore/simulation.h"

namespace simcore {
namespace {

TEST(QuantileSketchTest, NearestRankWithinRelativeAccuracy) {
  QuantileSketch q;
  std::vector<double> v;
  std::mt19937_64 gen(3);
  std::lognormal_distribution<double> d(2.0, 1.5);
  for (int i = 0; i < 10001; ++i) {
    v.push_back(d(gen));
    q.Add(v.back());
  }
  std::sort(v.begin(), v.end());
  for (double p : {0.05, 0.5, 0.95}) {
    const double exact = v[static_cast<size_t>(std::ceil(p * v.size())) - 1];
    EXPECT_NEAR(*q.Quantile(p), exact,
                exact * QuantileSketch::kRelativeAccuracy * 1.01)
        << p;
  }
  EXPECT_FALSE(QuantileSketch().Quantile(0.5).has_value());
  QuantileSketch z;
  z.Add(0.0);
  z.Add(-1.0);
  z.Add(kNoTtc);
  EXPECT_EQ(*z.Quantile(0.5), 0.0);
  EXPECT_TRUE(std::isinf(*z.Quantile(1.0)));
}

TEST(WilsonTest, KnownValues) {
  Interval w = Wilson95(10, 100);  // standard table value: [0.0552, 0.1744]
  EXPECT_NEAR(w.lo, 0.0552, 5e-4);
  EXPECT_NEAR(w.hi, 0.1744, 5e-4);
  Interval z = Wilson95(0, 50);
  EXPECT_EQ(z.lo, 0.0);
  EXPECT_NEAR(z.hi, 0.0714, 5e-4);
}

TEST(PointAggregatorTest, HandComputedPoint) {
  Params params;
  PointAggregator agg(params, Algorithm::kSD, 0.5);
  IterationRecord a;
  a.crashes = 2;
  a.energy_loss_j = 30000;
  a.min_gap_m = 0.05;
  a.min_ttc_s = 0.5;
  a.crash_records = {
      {2, 3.0, 5.0, 10000, VehicleType::kHV, VehicleType::kLeader},
      {4, 4.0, 6.0, 20000, VehicleType::kICV, VehicleType::kHV}};
  IterationRecord b;
  b.min_gap_m = 10.0;
  b.min_ttc_s = kNoTtc;
  agg.Add(a);
  agg.Add(b);
  SummaryPoint s = agg.Finish();
  EXPECT_EQ(s.iterations, 2u);
  EXPECT_DOUBLE_EQ(s.crash_rate, 2.0 / (2 * 10));
  EXPECT_DOUBLE_EQ(s.mean_crashes_per_iteration, 1.0);
  EXPECT_DOUBLE_EQ(s.any_crash_probability, 0.5);
  // Crashes per iteration {2, 0}: sd = sqrt(2), se = 1.
  EXPECT_NEAR(s.crash_rate_ci95.hi, (1.0 + 1.959964) / 10, 1e-6);
  EXPECT_EQ(s.crash_rate_ci95.lo, 0.0);
  EXPECT_DOUBLE_EQ(*s.energy_per_crash_mean_kj, 15.0);
  EXPECT_DOUBLE_EQ(s.mean_energy_loss_per_iteration_kj, 15.0);
  ASSERT_EQ(s.by_car.size(), 10u);
  EXPECT_EQ(s.by_car[0].car, 2);
  EXPECT_EQ(s.by_car[0].crashes, 1u);
  EXPECT_DOUBLE_EQ(s.by_car[0].probability, 0.5);
  EXPECT_EQ(s.by_car[2].crashes, 1u);
  EXPECT_EQ(s.energy_histogram_counts[0], 1u);  // 10 kJ in [0, 20)
  EXPECT_EQ(s.energy_histogram_counts[1], 1u);  // 20 kJ in [20, 40)
  EXPECT_EQ(s.energy_histogram_edges_kj.size(),
            s.energy_histogram_counts.size() + 1);
  EXPECT_DOUBLE_EQ(*s.min_gap_mean_m, 5.025);
  EXPECT_NEAR(*s.min_ttc_median_s, 0.5,
              0.5 * QuantileSketch::kRelativeAccuracy);
}

// Runs `n` iterations of one point and returns its summary.
SummaryPoint RunPoint(Algorithm alg, double mpr, int n, uint64_t seed = 2024) {
  Params params;
  Simulator sim(params);
  PointAggregator agg(params, alg, mpr);
  IterationRecord rec;
  for (int it = 0; it < n; ++it) {
    sim.Run(alg, mpr, seed, static_cast<uint64_t>(it), &rec);
    agg.Add(rec);
  }
  return agg.Finish();
}

// docs/model.md section 9 / the paper: danger attenuates down an all-HV
// platoon. 4000 iterations: the Wilson intervals of car 2 and car 11 are ~0.025
// wide.
TEST(ShapeTest, AllHvCrashProbabilityFallsFromFrontToBack) {
  SummaryPoint s = RunPoint(Algorithm::kSD, 0.0, 4000);
  const auto& c = s.by_car;
  EXPECT_LT(c[9].ci95.hi, c[0].ci95.lo) << "car 11 vs car 2";
  EXPECT_LT(c[2].ci95.hi, c[0].ci95.lo) << "car 4 vs car 2";
  double front = 0, back = 0;
  for (int i = 0; i < 5; ++i) front += c[i].probability;
  for (int i = 5; i < 10; ++i) back += c[i].probability;
  EXPECT_LT(back, front);
  for (const CarStats& car : c)
    EXPECT_LE(car.probability, c[0].probability) << car.car;
}

TEST(ShapeTest, SdCrashRateFallsWithMpr) {
  double previous_hi = 2.0;
  double previous_rate = 1.0;
  for (double mpr : {0.0, 0.3, 0.6, 1.0}) {
    SummaryPoint s = RunPoint(Algorithm::kSD, mpr, 2000);
    EXPECT_LT(s.crash_rate, previous_rate) << mpr;
    EXPECT_LT(s.crash_rate_ci95.hi, previous_hi) << mpr;
    previous_rate = s.crash_rate;
    previous_hi =
        s.crash_rate_ci95.lo;  // the next point lies wholly below this one
  }
  EXPECT_LT(previous_rate, 0.005);  // near zero at MPR 1
}

}  // namespace
}  // namespace simcore
