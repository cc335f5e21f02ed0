// The study as the workers and the summary see it, rebuilt from its stored row:
// what to simulate (points, iterations, seed, parameters), never how.
#ifndef PLATOONLAB_STUDY_STUDY_PLAN_H_
#define PLATOONLAB_STUDY_STUDY_PLAN_H_

#include <cstdint>
#include <string>
#include <vector>

#include "simcore/params.h"
#include "simcore/status.h"
#include "simcore/types.h"
#include "study/study_row.h"

namespace platoonlab::study {

using simcore::Status;

struct StudyPlan {
  int64_t id = 0;
  std::string owner;
  int64_t seed = 0;
  int64_t iterations = 0;  // per point
  std::vector<simcore::Algorithm> algorithms;
  std::vector<double> mprs;
  simcore::Params params;
  int points() const {
    return static_cast<int>(algorithms.size() * mprs.size());
  }
  // Point `point_index` is algorithm point_index / mprs.size() at MPR
  // point_index % mprs.size().
  simcore::Algorithm algorithm_of(int point_index) const {
    return algorithms[static_cast<size_t>(point_index) / mprs.size()];
  }
  int mpr_index_of(int point_index) const {
    return static_cast<int>(static_cast<size_t>(point_index) % mprs.size());
  }
};

// Corruption when the stored request parts do not read back.
Status PlanFromRow(const StudyRow& row, StudyPlan* out);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_STUDY_PLAN_H_
