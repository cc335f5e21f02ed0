// What a study costs before it runs: its work in vehicle-steps, weighted by
// the algorithm, the peak memory of one chunk on one worker, and the size of
// its summary document. The server admits a study only if these are within
// its limits (POST /api/v1/studies answers 422 otherwise), bounds /trajectory
// by the same figures, and `platoonlab run` prints them before a long run.
//
// Every figure is an upper bound computed from the parameters alone: an
// iteration runs at most MaxSteps(params) steps (it may stop earlier when
// every car has stopped), a TKED solve at most tked.max_evaluations
// evaluations. docs/api.md ("Limits") states the formulas.
#ifndef PLATOONLAB_STUDY_COST_MODEL_H_
#define PLATOONLAB_STUDY_COST_MODEL_H_

#include <cstdint>
#include <string>
#include <vector>

#include "simcore/params.h"
#include "simcore/types.h"
#include "study/study_spec.h"

namespace platoonlab::study {

// Iterations of the largest chunk [-]; at least jobs::kChunkIterations (a
// static_assert in jobs/chunk.cc keeps the two in step).
inline constexpr int64_t kCostChunkIterations = 64;

// Steps one iteration may run [-]: ceil(t_max / dt) (it ends at t_max).
int64_t MaxSteps(const simcore::Params& params);
// TKED's horizon H in steps [-]: round(horizon / dt), at least 1.
int64_t HorizonSteps(const simcore::Params& params);
// Histogram bins of the energy-loss histogram [-].
int64_t EnergyBins(const simcore::Params& params);

// Cost of one vehicle-step of `algorithm` in SD vehicle-steps [-] (SD = 1):
// measured weights for DB, SD and SMC; TKED's grows with its prediction
// tables (H x blocks) and its evaluation cap (cost_model.cc says how); plus
// the driver model's extra (hv.model; 0 for the paper's).
double AlgorithmWeight(simcore::Algorithm algorithm,
                       const simcore::Params& params);

// Predicted peak bytes of one chunk of `iterations` iterations of `algorithm`
// on one worker: the simulator's buffers, the HV drivers' speed histories,
// TKED's tables and optimizer storage, and the chunk's records.
int64_t ChunkPeakBytes(simcore::Algorithm algorithm,
                       const simcore::Params& params, int64_t iterations);

// Upper bound of the bytes of the summary document (GET .../summary and
// `platoonlab run --json`): a fixed part per point, per car and per bin.
int64_t SummaryBytesBound(const StudySpec& spec);

// One iteration recomputed with its trace (GET .../trajectory): samples
// (steps + 1) x cars, and the bytes of the trace and of its JSON answer.
struct TrajectoryCost {
  int64_t samples = 0;
  double cost = 0.0;  // weighted vehicle-steps (SD = 1) of the iteration
  int64_t bytes = 0;  // trace in memory + the JSON text
};
TrajectoryCost EstimateTrajectory(simcore::Algorithm algorithm,
                                  const simcore::Params& params);

struct CostEstimate {
  int64_t max_steps = 0;      // per iteration
  int64_t vehicle_steps = 0;  // iterations x points x cars x max_steps
  // Weighted vehicle-steps (SD = 1): what --max-study-cost limits.
  double weighted_cost = 0.0;
  // The most expensive single iteration of the study, weighted [-].
  double iteration_cost = 0.0;
  // Predicted wall time on one core [s]: weighted_cost x kSdNanosPerStep.
  double core_seconds = 0.0;
  int64_t chunk_peak_bytes = 0;  // the largest chunk's, one worker
  int64_t summary_bytes = 0;     // bound of the summary document
  // A sweep study is admitted by its total over the sweep points: how many
  // there are and what is swept ("hv.reaction_time_s.mean x ..."); 1 and ""
  // without a sweep.
  int64_t sweep_points = 1;
  std::string sweep_keys;
  // A sensitivity study (a one-at-a-time sweep): its keys' steps are the
  // points, and an answer over a limit names "keys".
  bool one_at_a_time = false;
};

// Measured time of one SD vehicle-step [ns] (cost_model.cc says how).
inline constexpr double kSdNanosPerStep = 30.0;

CostEstimate EstimateCost(const StudySpec& spec);

// The server's admission limits (GET /api/v1/limits lists them).
struct CostLimits {
  double max_study_cost = 1e12;              // weighted vehicle-steps
  int64_t max_chunk_bytes = 128ll << 20;     // --max-chunk-memory
  int64_t max_summary_bytes = 64ll << 20;    // summary document
  double max_trajectory_cost = 3e8;          // one traced iteration
  int64_t max_trajectory_samples = 1 << 18;  // (steps + 1) x cars
};

// One exceeded limit: which parameters drive it, the prediction and the limit.
struct CostViolation {
  std::string limit;       // "max_study_cost", "max_chunk_memory", ...
  std::string parameters;  // "iterations, mpr, algorithms, ..."
  double predicted = 0.0;
  double allowed = 0.0;
  std::string message;  // a sentence naming all of the above
};

// Empty when `estimate` is within `limits`.
std::vector<CostViolation> CheckCost(const CostEstimate& estimate,
                                     const CostLimits& limits);

// "1.2e+09 vehicle-steps (~36 s on one core), chunk peak 3.1 MiB, ..."
std::string DescribeCost(const CostEstimate& estimate);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_COST_MODEL_H_
