#include "study/cost_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "simcore/catalogue.h"

namespace platoonlab::study {
namespace {

using simcore::Algorithm;
using simcore::Params;

// The weights of a vehicle-step per algorithm (SD = 1) and the controllers'
// memory are the catalogue's (simcore/src/catalogue.cc, with how they were
// measured).

constexpr int64_t kMiB = 1 << 20;

// Bytes of one summary point in the document (dump(2) text), per part: an
// upper bound from the longest text of each number (a double prints in at
// most 24 characters, a count in at most 20) and its indentation.
constexpr int64_t kSummaryPointBytes = 2048;
constexpr int64_t kSummaryCarBytes = 320;
constexpr int64_t kSummaryBinBytes = 2 * (10 + 24 + 2);
constexpr int64_t kSummaryConfigBytes = 8192;

// One trace sample: the struct, and its JSON object in the answer (nine
// fields, names included, numbers of at most 24 characters).
constexpr int64_t kTraceSampleBytes = sizeof(simcore::TraceSample);
constexpr int64_t kTraceSampleJsonBytes = 320;

int64_t SaturatingMul(int64_t a, int64_t b) {
  if (a == 0 || b == 0) return 0;
  if (a > INT64_MAX / b) return INT64_MAX;
  return a * b;
}

std::string Mib(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / kMiB);
  return buf;
}

std::string Sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

int64_t MaxSteps(const Params& p) {
  const double steps = std::ceil(p.time.t_max_s / p.time.dt_s - 1e-9);
  return std::max<int64_t>(1, static_cast<int64_t>(std::min(steps, 1e15)));
}

int64_t HorizonSteps(const Params& p) {
  const double h = std::round(p.tked.horizon_s / p.time.dt_s);
  return std::max<int64_t>(1, static_cast<int64_t>(std::min(h, 1e15)));
}

int64_t EnergyBins(const Params& p) {
  const double bins =
      std::ceil(p.stats.energy_max_kj / p.stats.energy_bin_kj - 1e-9);
  return std::max<int64_t>(1, static_cast<int64_t>(std::min(bins, 1e15)));
}

double AlgorithmWeight(Algorithm algorithm, const Params& params) {
  // The driver model's extra (0 for the paper's) on every vehicle-step, an
  // upper bound for the ICVs' share.
  return simcore::AlgorithmInfoOf(algorithm).cost_weight(params) +
         simcore::DriverModelInfoOf(params.hv.model).extra_cost_weight;
}

int64_t ChunkPeakBytes(Algorithm algorithm, const Params& p,
                       int64_t iterations) {
  const int64_t n = p.platoon.n_vehicles;
  // The simulator: per car a dozen doubles and flags (pipeline, platoon,
  // drivers), the V2V channel's ring (speed and acceleration of every car
  // over comm_delay + 1 steps) and its messages, and the HV drivers' own
  // (the driver catalogue's driver_bytes: the histories of their delays).
  int64_t bytes =
      64 * 1024 + n * 256 + 16 * n * (p.icv.comm_delay_steps + 1) + 24 * n;
  bytes += simcore::DriverModelInfoOf(p.hv.model).driver_bytes(p);
  // The controller's own tables (TKED's problem and NLopt's storage).
  bytes += simcore::AlgorithmInfoOf(algorithm).controller_bytes(p);
  // The chunk's records: each with its layout (n bytes) and at most n - 1
  // crash records; then the writer's copy of them.
  const int64_t record =
      static_cast<int64_t>(sizeof(simcore::IterationRecord)) + n + 32 +
      (n - 1) * static_cast<int64_t>(sizeof(simcore::CrashRecord));
  bytes += 2 * iterations * record;
  return bytes;
}

int64_t SummaryBytesBound(const StudySpec& spec) {
  const int64_t points =
      static_cast<int64_t>(spec.algorithms.size() * spec.mprs.size());
  const int64_t per_point = kSummaryPointBytes +
                            kSummaryCarBytes * spec.params.platoon.n_vehicles +
                            kSummaryBinBytes * (EnergyBins(spec.params) + 1);
  return kSummaryConfigBytes + SaturatingMul(points, per_point);
}

TrajectoryCost EstimateTrajectory(Algorithm algorithm, const Params& p) {
  TrajectoryCost t;
  const int64_t n = p.platoon.n_vehicles;
  const int64_t steps = MaxSteps(p);
  t.samples = SaturatingMul(steps + 1, n);
  t.cost = static_cast<double>(steps) * n * AlgorithmWeight(algorithm, p);
  t.bytes = ChunkPeakBytes(algorithm, p, 1) +
            SaturatingMul(t.samples, kTraceSampleBytes + kTraceSampleJsonBytes);
  return t;
}

CostEstimate EstimateCost(const StudySpec& spec) {
  if (!spec.sweep.empty()) {
    // The total over the sweep points, each priced with its own parameters
    // (a swept platoon size or horizon changes the cost of its points).
    CostEstimate total;
    StudySpec point = spec;
    point.sweep.clear();
    const int64_t n = SweepPoints(spec.sweep);
    double vehicle_steps = 0.0;
    for (int64_t i = 0; i < n; ++i) {
      point.params = ParamsAtSweepPoint(spec.params, spec.sweep, i);
      const CostEstimate e = EstimateCost(point);
      total.max_steps = std::max(total.max_steps, e.max_steps);
      vehicle_steps += static_cast<double>(e.vehicle_steps);
      total.weighted_cost += e.weighted_cost;
      total.iteration_cost = std::max(total.iteration_cost, e.iteration_cost);
      total.core_seconds += e.core_seconds;
      total.chunk_peak_bytes =
          std::max(total.chunk_peak_bytes, e.chunk_peak_bytes);
      total.summary_bytes =
          std::min<int64_t>(total.summary_bytes + e.summary_bytes -
                                (i > 0 ? kSummaryConfigBytes : 0),
                            INT64_MAX / 2);
    }
    total.vehicle_steps = static_cast<int64_t>(std::min(vehicle_steps, 9.2e18));
    total.sweep_points = n;
    total.one_at_a_time = OneAtATime(spec.sweep);
    for (const SweepAxis& a : spec.sweep) {
      if (!total.sweep_keys.empty())
        total.sweep_keys += total.one_at_a_time ? " + " : " x ";
      // One at a time: a key's steps besides the base.
      const size_t n = a.values.size() - (total.one_at_a_time ? 1 : 0);
      total.sweep_keys += a.key + " (" + std::to_string(n) + ")";
    }
    return total;
  }
  CostEstimate e;
  const Params& p = spec.params;
  e.max_steps = MaxSteps(p);
  const double cars = p.platoon.n_vehicles;
  const double per_alg_steps = static_cast<double>(spec.iterations) *
                               static_cast<double>(spec.mprs.size()) * cars *
                               static_cast<double>(e.max_steps);
  double vehicle_steps = 0.0;
  for (Algorithm a : spec.algorithms) {
    const double w = AlgorithmWeight(a, p);
    vehicle_steps += per_alg_steps;
    e.weighted_cost += per_alg_steps * w;
    e.iteration_cost =
        std::max(e.iteration_cost, cars * static_cast<double>(e.max_steps) * w);
    const int64_t chunk = std::min(spec.iterations, kCostChunkIterations);
    e.chunk_peak_bytes =
        std::max(e.chunk_peak_bytes, ChunkPeakBytes(a, p, chunk));
  }
  e.vehicle_steps = static_cast<int64_t>(std::min(vehicle_steps, 9.2e18));
  e.core_seconds = e.weighted_cost * kSdNanosPerStep * 1e-9;
  e.summary_bytes = SummaryBytesBound(spec);
  return e;
}

std::vector<CostViolation> CheckCost(const CostEstimate& e,
                                     const CostLimits& limits) {
  std::vector<CostViolation> out;
  // A sweep multiplies the points: the answer names it first.
  const std::string sweep_params =
      e.sweep_keys.empty() ? "" : (e.one_at_a_time ? "keys, " : "sweep, ");
  const std::string sweep_text =
      e.sweep_keys.empty() ? ""
      : e.one_at_a_time
          ? " over the sensitivity steps of " + e.sweep_keys + ": " +
                std::to_string(e.sweep_points) + " runs with the base"
          : " over the sweep of " + e.sweep_keys + ": " +
                std::to_string(e.sweep_points) + " sweep points";
  if (e.weighted_cost > limits.max_study_cost) {
    out.push_back(
        {"max_study_cost",
         sweep_params +
             "iterations, mpr, algorithms, params.platoon.n_vehicles, "
             "params.time.t_max_s, params.time.dt_s (TKED: "
             "params.tked.horizon_s, params.tked.blocks, "
             "params.tked.max_evaluations)",
         e.weighted_cost, limits.max_study_cost,
         "the study's predicted cost is " + Sci(e.weighted_cost) +
             " vehicle-steps (iterations x MPR points x cars x " +
             std::to_string(e.max_steps) + " steps, weighted by algorithm; ~" +
             Sci(e.core_seconds) + " s on one core)" + sweep_text +
             "; the server's limit is " + Sci(limits.max_study_cost) +
             " (serve --max-study-cost)"});
  }
  if (e.chunk_peak_bytes > limits.max_chunk_bytes) {
    out.push_back(
        {"max_chunk_memory",
         "params.platoon.n_vehicles, params.time.dt_s, params.tked.horizon_s, "
         "params.tked.blocks, params.tked.lbfgs_memory, "
         "params.hv.reaction_time_s.max",
         static_cast<double>(e.chunk_peak_bytes),
         static_cast<double>(limits.max_chunk_bytes),
         "one chunk's predicted peak memory is " +
             Mib(static_cast<double>(e.chunk_peak_bytes)) +
             "; the server's limit is " +
             Mib(static_cast<double>(limits.max_chunk_bytes)) +
             " (serve --max-chunk-memory)"});
  }
  if (e.summary_bytes > limits.max_summary_bytes) {
    out.push_back(
        {"max_summary_bytes",
         sweep_params +
             "algorithms, mpr, params.platoon.n_vehicles, "
             "params.stats.energy_max_kj, params.stats.energy_bin_kj",
         static_cast<double>(e.summary_bytes),
         static_cast<double>(limits.max_summary_bytes),
         "the summary document could grow to " +
             Mib(static_cast<double>(e.summary_bytes)) +
             " (points x (2 KiB + 320 B per car + 72 B per histogram bin)); "
             "the limit is " +
             Mib(static_cast<double>(limits.max_summary_bytes))});
  }
  return out;
}

std::string DescribeCost(const CostEstimate& e) {
  return "predicted cost " + Sci(e.weighted_cost) + " vehicle-steps (" +
         Sci(static_cast<double>(e.vehicle_steps)) + " unweighted, at most " +
         std::to_string(e.max_steps) + " steps per iteration; ~" +
         Sci(e.core_seconds) + " s on one core), one iteration at most " +
         Sci(e.iteration_cost) + ", chunk peak memory " +
         Mib(static_cast<double>(e.chunk_peak_bytes)) + ", summary at most " +
         Mib(static_cast<double>(e.summary_bytes));
}

}  // namespace platoonlab::study
