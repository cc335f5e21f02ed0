// Per-(algorithm, MPR) statistics of docs/model.md section 7, streamed: memory
// does not grow with the number of iterations. Records must be added in
// iteration order (sums are taken in that order so the figures do not depend on
// how the work was split).
#ifndef SIMCORE_STATS_H_
#define SIMCORE_STATS_H_

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "simcore/params.h"
#include "simcore/types.h"

namespace simcore {

// Nearest-rank quantiles within a relative error of kRelativeAccuracy, from
// logarithmic buckets (DDSketch-style). Values <= 0 share one bucket reported
// as 0; +infinity has its own bucket. Deterministic and order-independent.
//
// The buckets' counts are kept in pages of kPageBuckets adjacent buckets,
// allocated as values reach them, and found through a directory over the
// occupied pages' index range: 16 bits a bucket, the multiples of 2^16 of the
// few buckets that pass them in a tree; about 2 bytes a bucket where the
// values are dense, one 32-byte page where they are sparse (a tree node a
// bucket cost 48).
class QuantileSketch {
 public:
  static constexpr double kRelativeAccuracy = 5e-4;
  static constexpr int kPageShift = 4;
  static constexpr int kPageBuckets = 1 << kPageShift;
  void Add(double value) { Add(value, 1); }
  // Adds `times` copies of `value`.
  void Add(double value, uint64_t times);
  uint64_t count() const { return count_; }
  // The q-quantile (q in [0, 1]) by nearest rank; nullopt when empty.
  std::optional<double> Quantile(double q) const;
  // The heap memory held [bytes] (capacities, not sizes).
  int64_t bytes() const;

 private:
  struct Page {
    uint16_t counts[kPageBuckets] = {};  // the low 16 bits
  };
  static constexpr int32_t kNoPage = -1;
  void GrowDirectory(int page_index);

  std::vector<int32_t> directory_;  // page index - first_page_ -> pages_ slot
  int first_page_ = 0;
  std::vector<Page> pages_;  // in the order first taken
  // The multiples of 2^16 of the buckets whose count passed 16 bits: at most
  // count() / 2^16 of them.
  std::map<int, uint64_t> high_counts_;
  uint64_t zeros_ = 0;
  uint64_t infinities_ = 0;
  uint64_t count_ = 0;
};

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

struct CarStats {
  int car = 0;               // 2..n
  uint64_t crashes = 0;      // recorded crashes at this car (pair car-1, car)
  double probability = 0.0;  // crashes / iterations
  Interval ci95;             // Wilson score interval
};

// The statistics of one surrogate safety measure over the values taken
// (docs/summary.md, summary/2): empty (n = 0, nullopt) when there are none.
struct MeasureStats {
  uint64_t n = 0;
  std::optional<double> mean;
  std::optional<Interval> ci95;  // mean +- 1.96 standard errors (n >= 2)
  std::optional<double> p5, median, p95;
};

// Streams one measure: sums in the order taken, quantiles by sketch.
class MeasureAccumulator {
 public:
  void Add(double value);
  MeasureStats Finish() const;
  // The heap memory held [bytes] (the sketch's).
  int64_t bytes() const { return sketch_.bytes(); }

 private:
  uint64_t n_ = 0;
  double sum_ = 0.0, sum_squares_ = 0.0;
  QuantileSketch sketch_;
};

// The surrogate safety measures of a point (docs/model.md section 7b).
// Records stored before migrations/0007 have none ("not recorded").
struct SsmPointStats {
  uint64_t recorded_iterations = 0;    // tet_s not NaN
  uint64_t unrecorded_iterations = 0;  // stored before the measures
  MeasureStats tet_s, tit_s2, drac_max_mps2;
  MeasureStats mttc_min_s;      // over the iterations with an MTTC
  uint64_t mttc_none = 0;       // recorded iterations with no MTTC
  uint64_t drac_conflicts = 0;  // drac_max_mps2 > ssm.drac_threshold_mps2
  double drac_conflict_probability = 0.0;  // / recorded_iterations
  Interval drac_conflict_ci95;             // Wilson
  uint64_t recorded_crashes = 0, unrecorded_crashes = 0;
  MeasureStats delta_v_front_mps, delta_v_rear_mps, injury_risk;
  struct Car {
    int car = 0;  // the striking car, 2..n
    MeasureStats delta_v_front_mps, delta_v_rear_mps, injury_risk;
  };
  std::vector<Car> by_car;
};

struct SummaryPoint {
  Algorithm algorithm = Algorithm::kSD;
  double mpr = 0.0;
  uint64_t iterations = 0;
  uint64_t crashes = 0;
  double crash_rate = 0.0;   // crashes / (iterations * followers)
  Interval crash_rate_ci95;  // from the standard error of crashes per iteration
  double any_crash_probability = 0.0;
  double mean_crashes_per_iteration = 0.0;
  // Energy loss per recorded crash [kJ]; empty when no crash was recorded.
  std::optional<double> energy_per_crash_mean_kj, energy_per_crash_median_kj,
      energy_per_crash_p95_kj;
  double mean_energy_loss_per_iteration_kj = 0.0;
  std::vector<CarStats> by_car;
  std::vector<double> energy_histogram_edges_kj;  // counts.size() + 1 edges
  std::vector<uint64_t> energy_histogram_counts;
  std::optional<double> min_gap_mean_m, min_gap_p5_m;
  // nullopt when no iteration ever had a closing pair (infinite TTC).
  std::optional<double> min_ttc_median_s, min_ttc_p5_s;
  uint64_t solver_solves = 0;
  uint64_t solver_fallbacks = 0;
  uint64_t solver_evaluations = 0;
  uint64_t steps = 0;
  SsmPointStats ssm;  // summary/2 only
};

// The energy histogram's edges, shared by every point of a study.
std::vector<double> EnergyHistogramEdges(const StatsParams& stats);

// Wilson score 95 % interval for k successes in n trials.
Interval Wilson95(uint64_t k, uint64_t n);

class PointAggregator {
 public:
  PointAggregator(const Params& params, Algorithm algorithm, double mpr);
  void Add(const IterationRecord& record);
  uint64_t iterations() const { return iterations_; }
  SummaryPoint Finish() const;
  // The memory held [bytes]: the object, its vectors' capacities and the
  // sketches' pages.
  int64_t bytes() const;

 private:
  Algorithm algorithm_;
  double mpr_;
  int followers_;
  std::vector<double> edges_;
  uint64_t iterations_ = 0;
  uint64_t crashes_ = 0;
  uint64_t crashes_squared_ = 0;
  uint64_t iterations_with_crash_ = 0;
  double energy_sum_j_ = 0.0;
  std::vector<uint64_t> by_car_;
  std::vector<uint64_t> hist_;
  QuantileSketch energy_per_crash_;
  double min_gap_sum_ = 0.0;
  QuantileSketch min_gap_;
  QuantileSketch min_ttc_;
  uint64_t solves_ = 0, fallbacks_ = 0, evaluations_ = 0, steps_ = 0;
  // The surrogate safety measures (summary/2).
  double drac_threshold_mps2_;
  uint64_t ssm_recorded_ = 0, ssm_unrecorded_ = 0, mttc_none_ = 0,
           drac_conflicts_ = 0, crashes_recorded_ = 0, crashes_unrecorded_ = 0;
  MeasureAccumulator tet_, tit_, drac_, mttc_;
  struct CrashMeasures {
    MeasureAccumulator front, rear, risk;
  };
  CrashMeasures crash_measures_;
  std::vector<CrashMeasures> crash_measures_by_car_;  // index = car
};

}  // namespace simcore

#endif  // SIMCORE_STATS_H_
