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
#include "study/sweep.h"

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
  std::vector<SweepAxis> sweep;  // empty: the MPR only
  // The points of one algorithm: MPRs x sweep points (study/sweep.h).
  int grid_points() const {
    return static_cast<int>(mprs.size() * SweepPoints(sweep));
  }
  int points() const {
    return static_cast<int>(algorithms.size()) * grid_points();
  }
  // Point `point_index` is algorithm point_index / grid_points() at the grid
  // point (the stored `mpr_index`, = the MPR's index without a sweep)
  // point_index % grid_points().
  simcore::Algorithm algorithm_of(int point_index) const {
    return algorithms[static_cast<size_t>(point_index / grid_points())];
  }
  int mpr_index_of(int point_index) const {
    return point_index % grid_points();
  }
  // The MPR and the sweep point of grid point `grid`.
  double mpr_of(int grid) const {
    return mprs[static_cast<size_t>(grid) % mprs.size()];
  }
  int64_t sweep_index_of(int grid) const {
    return static_cast<int64_t>(static_cast<size_t>(grid) / mprs.size());
  }
  // The parameters at grid point `grid` (`params` without a sweep).
  simcore::Params params_at(int grid) const {
    return sweep.empty()
               ? params
               : ParamsAtSweepPoint(params, sweep, sweep_index_of(grid));
  }
  std::vector<std::pair<std::string, double>> sweep_values_at(int grid) const {
    return SweepValuesAt(sweep, sweep_index_of(grid));
  }
};

// Corruption when the stored request parts do not read back.
Status PlanFromRow(const StudyRow& row, StudyPlan* out);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_STUDY_PLAN_H_
