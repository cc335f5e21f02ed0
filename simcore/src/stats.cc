#include "simcore/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "det_math.h"

namespace simcore {
namespace {

const double kGamma = (1.0 + QuantileSketch::kRelativeAccuracy) /
                      (1.0 - QuantileSketch::kRelativeAccuracy);
// log and pow are our own (det_math.h): the same bits on every CPU.
const double kLogGamma = DetLog(kGamma);
constexpr double kZ95 = 1.959963984540054;

}  // namespace

void QuantileSketch::Add(double value, uint64_t times) {
  if (times == 0) return;
  count_ += times;
  if (std::isinf(value) && value > 0) {
    infinities_ += times;
    return;
  }
  if (!(value > 0.0)) {
    zeros_ += times;
    return;
  }
  // Bucket i holds (gamma^(i-1), gamma^i].
  const int index = static_cast<int>(std::ceil(DetLog(value) / kLogGamma));
  const int page_index = index >> kPageShift;  // floor(index / kPageBuckets)
  if (page_index < first_page_ ||
      page_index >= first_page_ + static_cast<int>(directory_.size()))
    GrowDirectory(page_index);
  int32_t& slot = directory_[page_index - first_page_];
  if (slot == kNoPage) {
    slot = static_cast<int32_t>(pages_.size());
    // Growth by a quarter, not double: less held idle for the copies.
    if (pages_.size() == pages_.capacity())
      pages_.reserve(pages_.size() + pages_.size() / 4 + 8);
    pages_.emplace_back();
  }
  uint16_t& low = pages_[slot].counts[index & (kPageBuckets - 1)];
  const uint64_t total = uint64_t{low} + times;
  low = static_cast<uint16_t>(total);
  if (total >> 16) high_counts_[index] += total & ~uint64_t{0xffff};
}

void QuantileSketch::GrowDirectory(int page_index) {
  if (directory_.empty()) {
    first_page_ = page_index;
    directory_.assign(1, kNoPage);
    return;
  }
  int lo = std::min(first_page_, page_index);
  int hi = std::max(first_page_ + static_cast<int>(directory_.size()) - 1,
                    page_index);
  // Headroom on the side that grew, so that a widening range costs amortized
  // constant time a page.
  const int headroom = (hi - lo + 1) / 4;
  if (page_index < first_page_) {
    lo -= headroom;
  } else {
    hi += headroom;
  }
  std::vector<int32_t> grown(static_cast<size_t>(hi - lo + 1), kNoPage);
  std::copy(directory_.begin(), directory_.end(),
            grown.begin() + (first_page_ - lo));
  directory_ = std::move(grown);
  first_page_ = lo;
}

std::optional<double> QuantileSketch::Quantile(double q) const {
  if (count_ == 0) return std::nullopt;
  // Nearest rank, 1-based: the smallest value with at least ceil(q n) values <=
  // it.
  uint64_t rank =
      static_cast<uint64_t>(std::ceil(q * static_cast<double>(count_)));
  rank = std::clamp<uint64_t>(rank, 1, count_);
  if (rank <= zeros_) return 0.0;
  uint64_t seen = zeros_;
  // Pages in index order, whole while they end below the rank; then the
  // buckets of the page that reaches it (an empty bucket never does). The
  // high parts are in index order too, each in a page taken.
  auto high = high_counts_.begin();
  for (size_t d = 0; d < directory_.size(); ++d) {
    const int32_t slot = directory_[d];
    if (slot == kNoPage) continue;
    const Page& page = pages_[slot];
    const int page_index = first_page_ + static_cast<int>(d);
    uint64_t total = 0;
    for (int i = 0; i < kPageBuckets; ++i) total += page.counts[i];
    const auto page_high = high;
    while (high != high_counts_.end() &&
           (high->first >> kPageShift) == page_index) {
      total += high->second;
      ++high;
    }
    if (seen + total < rank) {
      seen += total;
      continue;
    }
    const int first = page_index * kPageBuckets;
    auto h = page_high;
    for (int i = 0; i < kPageBuckets; ++i) {
      seen += page.counts[i];
      if (h != high && h->first == first + i) {
        seen += h->second;
        ++h;
      }
      if (seen >= rank)
        return 2.0 * DetPowInt(kGamma, first + i) / (kGamma + 1.0);
    }
  }
  return std::numeric_limits<double>::infinity();
}

int64_t QuantileSketch::bytes() const {
  // A tree node of high_counts_: three pointers, a colour, the pair.
  constexpr int64_t kHighNode =
      4 * sizeof(void*) + sizeof(std::pair<int, uint64_t>);
  return static_cast<int64_t>(directory_.capacity() * sizeof(int32_t) +
                              pages_.capacity() * sizeof(Page)) +
         static_cast<int64_t>(high_counts_.size()) * kHighNode;
}

std::vector<double> EnergyHistogramEdges(const StatsParams& stats) {
  std::vector<double> edges;
  const int bins = static_cast<int>(
      std::ceil(stats.energy_max_kj / stats.energy_bin_kj - 1e-9));
  for (int i = 0; i <= bins; ++i)
    edges.push_back(std::min(i * stats.energy_bin_kj, stats.energy_max_kj));
  return edges;
}

Interval Wilson95(uint64_t k, uint64_t n) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = kZ95 * kZ95;
  const double denom = 1.0 + z2 / nn;
  const double center = (p + z2 / (2.0 * nn)) / denom;
  const double half =
      kZ95 * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / denom;
  // The bounds are exactly 0 and 1 at k = 0 and k = n (rounding aside).
  return {k == 0 ? 0.0 : std::max(0.0, center - half),
          k == n ? 1.0 : std::min(1.0, center + half)};
}

void MeasureAccumulator::Add(double value) {
  ++n_;
  sum_ += value;
  sum_squares_ += value * value;
  sketch_.Add(value);
}

MeasureStats MeasureAccumulator::Finish() const {
  MeasureStats m;
  m.n = n_;
  if (n_ == 0) return m;
  const double n = static_cast<double>(n_);
  const double mean = sum_ / n;
  m.mean = mean;
  if (n_ > 1) {
    const double var =
        std::max(0.0, (sum_squares_ - n * mean * mean) / (n - 1.0));
    const double half = kZ95 * std::sqrt(var / n);
    m.ci95 = Interval{mean - half, mean + half};
  }
  m.p5 = sketch_.Quantile(0.05);
  m.median = sketch_.Quantile(0.5);
  m.p95 = sketch_.Quantile(0.95);
  return m;
}

int64_t PointAggregator::bytes() const {
  int64_t n = static_cast<int64_t>(
      sizeof(*this) + edges_.capacity() * sizeof(double) +
      (by_car_.capacity() + hist_.capacity()) * sizeof(uint64_t) +
      crash_measures_by_car_.capacity() * sizeof(CrashMeasures));
  n += energy_per_crash_.bytes() + min_gap_.bytes() + min_ttc_.bytes();
  n += tet_.bytes() + tit_.bytes() + drac_.bytes() + mttc_.bytes();
  auto crash = [](const CrashMeasures& c) {
    return c.front.bytes() + c.rear.bytes() + c.risk.bytes();
  };
  n += crash(crash_measures_);
  for (const CrashMeasures& c : crash_measures_by_car_) n += crash(c);
  return n;
}

PointAggregator::PointAggregator(const Params& params, Algorithm algorithm,
                                 double mpr)
    : algorithm_(algorithm),
      mpr_(mpr),
      followers_(params.platoon.n_vehicles - 1),
      edges_(EnergyHistogramEdges(params.stats)),
      by_car_(params.platoon.n_vehicles + 1, 0),
      hist_(edges_.size() - 1, 0),
      drac_threshold_mps2_(params.ssm.drac_threshold_mps2),
      crash_measures_by_car_(params.platoon.n_vehicles + 1) {}

void PointAggregator::Add(const IterationRecord& r) {
  ++iterations_;
  const uint64_t c = static_cast<uint64_t>(r.crashes);
  crashes_ += c;
  crashes_squared_ += c * c;
  if (c > 0) ++iterations_with_crash_;
  energy_sum_j_ += r.energy_loss_j;
  for (const CrashRecord& crash : r.crash_records) {
    if (crash.car >= 0 && crash.car < static_cast<int>(by_car_.size()))
      ++by_car_[crash.car];
    const double kj = crash.energy_loss_j / 1000.0;
    energy_per_crash_.Add(kj);
    auto it = std::upper_bound(edges_.begin(), edges_.end(), kj);
    size_t bin =
        it == edges_.begin() ? 0 : static_cast<size_t>(it - edges_.begin()) - 1;
    hist_[std::min(bin, hist_.size() - 1)] += 1;
    if (std::isnan(crash.delta_v_front_mps)) {
      ++crashes_unrecorded_;
    } else {
      ++crashes_recorded_;
      for (CrashMeasures* m :
           {&crash_measures_,
            crash.car >= 0 &&
                    crash.car < static_cast<int>(crash_measures_by_car_.size())
                ? &crash_measures_by_car_[crash.car]
                : nullptr}) {
        if (!m) continue;
        m->front.Add(crash.delta_v_front_mps);
        m->rear.Add(crash.delta_v_rear_mps);
        m->risk.Add(crash.injury_risk);
      }
    }
  }
  if (std::isnan(r.tet_s)) {
    ++ssm_unrecorded_;
  } else {
    ++ssm_recorded_;
    tet_.Add(r.tet_s);
    tit_.Add(r.tit_s2);
    drac_.Add(r.drac_max_mps2);
    if (r.drac_max_mps2 > drac_threshold_mps2_) ++drac_conflicts_;
    if (std::isfinite(r.mttc_min_s)) {
      mttc_.Add(r.mttc_min_s);
    } else {
      ++mttc_none_;
    }
  }
  min_gap_sum_ += r.min_gap_m;
  min_gap_.Add(r.min_gap_m);
  min_ttc_.Add(r.min_ttc_s);
  solves_ += static_cast<uint64_t>(r.solver_solves);
  fallbacks_ += static_cast<uint64_t>(r.solver_fallbacks);
  evaluations_ += static_cast<uint64_t>(r.solver_evaluations);
  steps_ += static_cast<uint64_t>(r.steps);
}

SummaryPoint PointAggregator::Finish() const {
  SummaryPoint s;
  s.algorithm = algorithm_;
  s.mpr = mpr_;
  s.iterations = iterations_;
  s.crashes = crashes_;
  const double n = static_cast<double>(iterations_);
  if (iterations_ > 0) {
    const double mean = static_cast<double>(crashes_) / n;
    s.mean_crashes_per_iteration = mean;
    s.crash_rate = mean / followers_;
    // Standard error of crashes per iteration (sample variance, n - 1).
    double se = 0.0;
    if (iterations_ > 1) {
      const double var =
          (static_cast<double>(crashes_squared_) - n * mean * mean) / (n - 1.0);
      se = std::sqrt(std::max(0.0, var) / n);
    }
    s.crash_rate_ci95 = {std::max(0.0, (mean - kZ95 * se) / followers_),
                         std::min(1.0, (mean + kZ95 * se) / followers_)};
    s.any_crash_probability = static_cast<double>(iterations_with_crash_) / n;
    s.mean_energy_loss_per_iteration_kj = energy_sum_j_ / 1000.0 / n;
    s.min_gap_mean_m = min_gap_sum_ / n;
    s.min_gap_p5_m = min_gap_.Quantile(0.05);
    auto median = min_ttc_.Quantile(0.5);
    auto p5 = min_ttc_.Quantile(0.05);
    if (median && std::isfinite(*median)) s.min_ttc_median_s = median;
    if (p5 && std::isfinite(*p5)) s.min_ttc_p5_s = p5;
  }
  if (crashes_ > 0) {
    s.energy_per_crash_mean_kj =
        energy_sum_j_ / 1000.0 / static_cast<double>(crashes_);
    s.energy_per_crash_median_kj = energy_per_crash_.Quantile(0.5);
    s.energy_per_crash_p95_kj = energy_per_crash_.Quantile(0.95);
  }
  for (int car = 2; car <= followers_ + 1; ++car) {
    CarStats cs;
    cs.car = car;
    cs.crashes = by_car_[car];
    cs.probability = iterations_ ? static_cast<double>(cs.crashes) / n : 0.0;
    cs.ci95 = Wilson95(cs.crashes, iterations_);
    s.by_car.push_back(cs);
  }
  s.energy_histogram_edges_kj = edges_;
  s.energy_histogram_counts = hist_;
  s.solver_solves = solves_;
  s.solver_fallbacks = fallbacks_;
  s.solver_evaluations = evaluations_;
  s.steps = steps_;
  SsmPointStats& m = s.ssm;
  m.recorded_iterations = ssm_recorded_;
  m.unrecorded_iterations = ssm_unrecorded_;
  m.tet_s = tet_.Finish();
  m.tit_s2 = tit_.Finish();
  m.drac_max_mps2 = drac_.Finish();
  m.mttc_min_s = mttc_.Finish();
  m.mttc_none = mttc_none_;
  m.drac_conflicts = drac_conflicts_;
  m.drac_conflict_probability = ssm_recorded_
                                    ? static_cast<double>(drac_conflicts_) /
                                          static_cast<double>(ssm_recorded_)
                                    : 0.0;
  m.drac_conflict_ci95 = Wilson95(drac_conflicts_, ssm_recorded_);
  m.recorded_crashes = crashes_recorded_;
  m.unrecorded_crashes = crashes_unrecorded_;
  m.delta_v_front_mps = crash_measures_.front.Finish();
  m.delta_v_rear_mps = crash_measures_.rear.Finish();
  m.injury_risk = crash_measures_.risk.Finish();
  for (int car = 2; car <= followers_ + 1; ++car) {
    const CrashMeasures& c = crash_measures_by_car_[car];
    m.by_car.push_back(
        {car, c.front.Finish(), c.rear.Finish(), c.risk.Finish()});
  }
  return s;
}

}  // namespace simcore
