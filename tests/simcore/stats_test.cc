// Statistics (docs/model.md section 7) and the qualitative shapes of section 9.
#include "simcore/stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "det_math.h"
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

// The sketch as it was first written, one tree node a bucket: the reference
// the paged sketch must answer exactly as.
class TreeSketch {
 public:
  void Add(double value) {
    ++count_;
    if (std::isinf(value) && value > 0) {
      ++infinities_;
    } else if (!(value > 0.0)) {
      ++zeros_;
    } else {
      ++buckets_[Index(value)];
    }
  }
  std::optional<double> Quantile(double q) const {
    if (count_ == 0) return std::nullopt;
    uint64_t rank =
        static_cast<uint64_t>(std::ceil(q * static_cast<double>(count_)));
    rank = std::clamp<uint64_t>(rank, 1, count_);
    if (rank <= zeros_) return 0.0;
    uint64_t seen = zeros_;
    for (const auto& [index, n] : buckets_) {
      seen += n;
      if (seen >= rank) return Value(index);
    }
    return std::numeric_limits<double>::infinity();
  }
  static int Index(double value) {
    return static_cast<int>(std::ceil(DetLog(value) / LogGamma()));
  }
  static double Value(int index) {
    return 2.0 * DetPowInt(Gamma(), index) / (Gamma() + 1.0);
  }
  const std::map<int, uint64_t>& buckets() const { return buckets_; }

 private:
  static double Gamma() {
    return (1.0 + QuantileSketch::kRelativeAccuracy) /
           (1.0 - QuantileSketch::kRelativeAccuracy);
  }
  static double LogGamma() { return DetLog(Gamma()); }
  std::map<int, uint64_t> buckets_;
  uint64_t zeros_ = 0, infinities_ = 0, count_ = 0;
};

bool SameBits(std::optional<double> a, std::optional<double> b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || std::memcmp(&*a, &*b, sizeof(double)) == 0;
}

// 10^6 values over 14 decades (log-uniform, and a lognormal bulk), zeros,
// negatives, +infinity and the extremes of the doubles: every quantile, at
// every tenth of the way, has the bits of the tree of buckets; the memory
// stays within the pages the values touched and a directory over their range,
// below a tree node a bucket.
TEST(QuantileSketchTest, WideSampleAnswersAsTheTreeOfBucketsInBoundedMemory) {
  QuantileSketch sketch;
  TreeSketch tree;
  std::mt19937_64 gen(19);
  std::uniform_real_distribution<double> exponent(-7.0, 7.0);
  std::lognormal_distribution<double> bulk(0.0, 2.0);
  std::uniform_int_distribution<int> kind(0, 99);
  std::vector<double> qs = {0.0, 1e-7, 1e-6,  0.001,      0.05,
                            0.5, 0.95, 0.999, 1.0 - 1e-7, 1.0};
  for (int i = 1; i < 200; ++i) qs.push_back(i / 200.0);
  const double special[] = {0.0,
                            -0.0,
                            -1.0,
                            -1e300,
                            std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::denorm_min(),
                            std::numeric_limits<double>::min(),
                            1e-300,
                            1e300,
                            std::numeric_limits<double>::max()};
  constexpr int kValues = 1000000;
  for (int i = 0; i < kValues; ++i) {
    const int k = kind(gen);
    double v;
    if (k < 2) {
      v = special[static_cast<size_t>(i) % std::size(special)];
    } else if (k < 50) {
      v = std::pow(10.0, exponent(gen));
    } else {
      v = bulk(gen);
    }
    sketch.Add(v);
    tree.Add(v);
    if ((i + 1) % (kValues / 10) == 0) {
      ASSERT_EQ(sketch.count(), static_cast<uint64_t>(i + 1));
      for (double q : qs)
        ASSERT_TRUE(SameBits(sketch.Quantile(q), tree.Quantile(q)))
            << "q " << q << " after " << i + 1 << ": "
            << sketch.Quantile(q).value_or(-1) << " vs "
            << tree.Quantile(q).value_or(-1);
    }
  }
  // The pages the buckets fall in, and the span of page indices.
  std::set<int> pages;
  for (const auto& [index, n] : tree.buckets())
    pages.insert(index >> QuantileSketch::kPageShift);
  const int64_t span = *pages.rbegin() - *pages.begin() + 1;
  const int64_t page_bytes = QuantileSketch::kPageBuckets * 2;
  const int64_t taken = static_cast<int64_t>(pages.size());
  // Pages: a quarter more than those taken (the vector's growth); the
  // directory: the span and a quarter of it as headroom on the side that grew,
  // which may include an earlier quarter on the other side (at most 25/16 of
  // the span); no bucket passed 2^16.
  const int64_t bound =
      page_bytes * (taken + taken / 4 + 8) + 4 * (span * 25 / 16 + 2);
  EXPECT_LE(sketch.bytes(), bound);
  EXPECT_GE(sketch.bytes(), page_bytes * static_cast<int64_t>(pages.size()));
  EXPECT_LT(sketch.bytes(), 2 << 20);
  // Even with the doubles' extremes widening the directory to every page
  // between them, less than the tree's 48 bytes a bucket.
  EXPECT_LT(sketch.bytes(), 48 * static_cast<int64_t>(tree.buckets().size()));
}

// Counts past a page's 16 bits, and past 32, are kept whole: adding many
// copies at once equals adding them one by one, and ranks beyond 2^16 and
// 2^32 land in the right bucket.
TEST(QuantileSketchTest, CountsBeyond32BitsAndManyCopiesAtOnce) {
  QuantileSketch one_by_one, at_once;
  for (double v : {0.5, 0.5, 0.5, 2.0, -1.0, 7.0, 7.0}) one_by_one.Add(v);
  at_once.Add(0.5, 3);
  at_once.Add(2.0, 1);
  at_once.Add(-1.0, 1);
  at_once.Add(7.0, 2);
  at_once.Add(9.0, 0);
  ASSERT_EQ(at_once.count(), one_by_one.count());
  for (double q = 0.0; q <= 1.0; q += 0.01)
    EXPECT_TRUE(SameBits(at_once.Quantile(q), one_by_one.Quantile(q))) << q;

  // One by one across 2^16 (a tree of buckets is the reference): the high
  // parts are found again in index order among the pages.
  QuantileSketch wide;
  TreeSketch tree;
  for (int i = 0; i < 3 * 65536 + 11; ++i) {
    const double v = i % 3 == 0 ? 1.0 : (i % 3 == 1 ? 1.0001 : 50.0 + i % 7);
    wide.Add(v);
    tree.Add(v);
  }
  for (double q = 0.0; q <= 1.0; q += 0.001)
    ASSERT_TRUE(SameBits(wide.Quantile(q), tree.Quantile(q))) << q;
  // A few pages and a directory over 4,000 buckets.
  EXPECT_LT(wide.bytes(), 4096);

  const uint64_t k32 = uint64_t{1} << 32;
  QuantileSketch big;
  big.Add(1.0, k32 - 1);  // the page's count at its limit
  big.Add(1.0);           // and past it, one at a time
  big.Add(1.0);
  big.Add(2.0, k32 + 2);  // past it at once
  ASSERT_EQ(big.count(), 2 * k32 + 3);
  const double one = TreeSketch::Value(TreeSketch::Index(1.0));
  const double two = TreeSketch::Value(TreeSketch::Index(2.0));
  // Rank 0.49 (2^33 + 3) < 2^32 + 1: the first bucket holds it; a count
  // wrapped at 32 bits would have left that bucket holding 1.
  EXPECT_EQ(*big.Quantile(0.49), one);
  EXPECT_EQ(*big.Quantile(0.5), two);
  EXPECT_EQ(*big.Quantile(1.0), two);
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
