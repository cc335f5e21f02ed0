// Runs a whole study in this process on a few threads (the CLI's `run`): every
// (algorithm, MPR) point in order, its iterations in chunks across threads,
// records aggregated and handed to the sink in iteration order, so that the
// output does not depend on the thread count or the chunk size.
#ifndef PLATOONLAB_JOBS_LOCAL_RUNNER_H_
#define PLATOONLAB_JOBS_LOCAL_RUNNER_H_

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "simcore/stats.h"
#include "simcore/types.h"
#include "study/study_spec.h"

namespace platoonlab::jobs {

using simcore::Status;

// Runs iterations [first, first + count) of one point into `out` (resized).
void RunChunk(const simcore::Params& params, simcore::Algorithm algorithm,
              double mpr, int64_t seed, uint64_t first, uint64_t count,
              std::vector<simcore::IterationRecord>* out);

// One (algorithm, MPR) point of the study being run.
struct LocalPoint {
  int point_index = 0;  // algorithm_index * n_mprs + mpr_index
  simcore::Algorithm algorithm = simcore::Algorithm::kSD;
  int mpr_index = 0;
  double mpr = 0.0;
};

struct LocalRunOptions {
  int threads = 1;
  // Iterations a thread takes at a time; 0: each algorithm's own chunk size
  // (ChunkSizeFor, its catalogue class), as the server runs it. The records
  // are the same for any chunking.
  int chunk_size = 64;
  int window =
      4096;  // iterations held in memory (and handed to the sink) at once
  // Called in iteration order with consecutive runs of records of one point (a
  // window of up to `window` iterations), on a thread of its own while the next
  // window is computed (one call at a time); an error stops the run.
  std::function<Status(const LocalPoint&,
                       std::span<const simcore::IterationRecord>)>
      sink;
  // Called after every window of chunks with (iterations done, total).
  std::function<void(int64_t done, int64_t total)> progress;
};

Status RunStudyLocally(const study::StudySpec& spec,
                       const LocalRunOptions& options,
                       std::vector<simcore::SummaryPoint>* points);

}  // namespace platoonlab::jobs

#endif  // PLATOONLAB_JOBS_LOCAL_RUNNER_H_
