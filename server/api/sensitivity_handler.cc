// /sensitivity: a sensitivity study's document (platoonlab.sensitivity/1, the
// one `platoonlab sensitivity` writes, study/sensitivity.h) from its stored
// records, paired by iteration; partial while the study runs.
#include <string>
#include <vector>

#include "api/handlers.h"
#include "api/json_response.h"
#include "api/query.h"
#include "study/sensitivity.h"
#include "study/study_status.h"

namespace platoonlab::api {

ApiResponse Handlers::Sensitivity(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {})) return *bad;
  study::StudyRow row;
  study::StudyPlan plan;
  if (auto err = LoadStudyPlan(reads_, req, &row, &plan)) return *err;
  if (!study::OneAtATime(plan.sweep)) {
    return Problem(404, "study " + std::to_string(row.id) +
                            " is not a sensitivity study (it was not "
                            "submitted with \"kind\": \"sensitivity\"); its "
                            "points compare with /compare");
  }
  std::vector<study::SensitivityStep> steps;
  Status s = study::StepsFromSweep(plan.sweep, &steps);
  if (!s.ok()) return StatusProblem(s);
  // Each run's iterations from 0 up to its first gap (one MPR: the grid
  // point is the sweep point).
  const int runs = plan.grid_points();
  std::vector<study::SensitivitySeries> series(static_cast<size_t>(runs));
  const std::string alg(simcore::AlgorithmName(plan.algorithms[0]));
  s = reads_->With([&](store::StudyStore& st) {
    for (int g = 0; g < runs; ++g) {
      study::SensitivitySeries& ps = series[static_cast<size_t>(g)];
      Status r = st.ForEachRecord(
          row.id, alg, g, 0, [&](const simcore::IterationRecord& rec) {
            if (rec.iteration != ps.crashes.size()) return false;
            ps.crashes.push_back(rec.crashes);
            ps.energy_kj.push_back(rec.energy_loss_j / 1000.0);
            return true;
          });
      if (!r.ok()) return r;
    }
    return Status::Ok();
  });
  if (!s.ok()) return StatusProblem(s);
  study::StudySpec spec;
  spec.algorithms = plan.algorithms;
  spec.mprs = plan.mprs;
  spec.iterations = plan.iterations;
  spec.seed = plan.seed;
  spec.params = plan.params;
  Json doc = study::SensitivityDocument(spec, steps, series);
  doc["partial"] = row.status != study::StudyStatus::kSuccessful;
  doc["progress"] = {{"status", study::Name(row.status)},
                     {"iterations_done", row.iterations_done},
                     {"iterations_total", row.iterations_total}};
  doc["study"] = row.id;
  doc["provenance"] = study::SensitivityProvenance(plan.params);
  return JsonResponse(200, doc);
}

}  // namespace platoonlab::api
