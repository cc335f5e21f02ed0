// A chunk: iterations [first, first + count) of one (algorithm, MPR) point of
// a study, the unit of work that runs in one go and commits in one
// transaction with its ledger row.
#ifndef PLATOONLAB_JOBS_CHUNK_H_
#define PLATOONLAB_JOBS_CHUNK_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "simcore/catalogue.h"
#include "simcore/types.h"
#include "store/study_store.h"
#include "study/study_plan.h"

namespace platoonlab::jobs {

// Iterations per chunk [-]: one commit each, by the algorithm's chunk size
// class in the catalogue (simcore/catalogue.h): a slow iteration (TKED's)
// costs ~2000x more.
inline constexpr int64_t kChunkIterations = 64;
inline constexpr int64_t kSlowChunkIterations = 8;
inline constexpr int64_t kTkedChunkIterations = kSlowChunkIterations;
int64_t ChunkSizeFor(simcore::ChunkSizeClass size_class);
int64_t ChunkSizeFor(simcore::Algorithm algorithm);

// [s] a rough prediction of one core's time for `iterations` iterations of
// `algorithm` under `params` (every iteration to t_max): the local pipeline's
// look-ahead (jobs/study_service.cc) and Slurm's task sizes.
double PredictedSeconds(const simcore::Params& params,
                        simcore::Algorithm algorithm, int64_t iterations);

struct Chunk {
  std::shared_ptr<const study::StudyPlan> plan;
  int point_index = 0;  // algorithm_index * n_mprs + mpr_index
  simcore::Algorithm algorithm = simcore::Algorithm::kSD;
  int mpr_index = 0;
  double mpr = 0.0;
  int64_t first = 0;
  int64_t count = 0;
  // PredictedSeconds [s] and study::ChunkPeakBytes [bytes] of it, set when
  // the service starts it (its share of the look-ahead).
  double predicted_s = 0.0;
  double predicted_bytes = 0.0;
};

// The records of iterations first, first + 1, ... of a point, as the writer
// commits them (the one place a ChunkWrite is filled).
store::ChunkWrite MakeChunkWrite(int64_t study_id, int point_index,
                                 simcore::Algorithm algorithm, int mpr_index,
                                 double mpr,
                                 std::vector<simcore::IterationRecord> records);

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_CHUNK_H_
