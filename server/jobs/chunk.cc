#include "jobs/chunk.h"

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
