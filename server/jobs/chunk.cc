#include "jobs/chunk.h"

#include <cmath>

#include "simcore/catalogue.h"
#include "study/cost_model.h"

namespace platoonlab::jobs {

// The cost model sizes a chunk's records by its largest chunk.
static_assert(study::kCostChunkIterations >= kChunkIterations &&
              study::kCostChunkIterations >= kSlowChunkIterations);

int64_t ChunkSizeFor(simcore::ChunkSizeClass size_class) {
  return size_class == simcore::ChunkSizeClass::kSlow ? kSlowChunkIterations
                                                      : kChunkIterations;
}

int64_t ChunkSizeFor(simcore::Algorithm algorithm) {
  return ChunkSizeFor(simcore::AlgorithmInfoOf(algorithm).chunk_size_class);
}

namespace {

// [s] per vehicle-step, a local estimate (SD/DB/SMC on one core of a 2020s
// machine); a slow algorithm's (the catalogue's chunk size class: TKED's
// optimisations) costs about 2000 times more.
constexpr double kSecondsPerVehicleStep = 25e-9;
constexpr double kSlowFactor = 2000.0;

}  // namespace

double PredictedSeconds(const simcore::Params& params,
                        simcore::Algorithm algorithm, int64_t iterations) {
  const double steps = std::ceil(params.time.t_max_s / params.time.dt_s);
  double seconds = static_cast<double>(iterations) * params.platoon.n_vehicles *
                   steps * kSecondsPerVehicleStep;
  if (simcore::AlgorithmInfoOf(algorithm).chunk_size_class ==
      simcore::ChunkSizeClass::kSlow)
    seconds *= kSlowFactor;
  return seconds;
}

store::ChunkWrite MakeChunkWrite(
    int64_t study_id, int point_index, simcore::Algorithm algorithm,
    int mpr_index, double mpr, std::vector<simcore::IterationRecord> records) {
  store::ChunkWrite write;
  write.study_id = study_id;
  write.point_index = point_index;
  write.algorithm = algorithm;
  write.mpr_index = mpr_index;
  write.mpr = mpr;
  write.first =
      records.empty() ? 0 : static_cast<int64_t>(records.front().iteration);
  write.records = std::move(records);
  return write;
}

}  // namespace platoonlab::jobs
