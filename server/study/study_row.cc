#include "study/study_row.h"

#include "study/config_json.h"

namespace platoonlab::study {

StudyRow NewStudyRow(const StudySpec& spec, const std::string& owner,
                     const std::string& now) {
  StudyRow r;
  r.name = spec.name;
  r.owner = owner;
  r.status = StudyStatus::kAccepted;
  r.seed = spec.seed;
  Json algs = Json::array();
  for (auto a : spec.algorithms) algs.push_back(simcore::AlgorithmName(a));
  r.algorithms_json = algs.dump();
  r.mprs_json = Json(spec.mprs).dump();
  r.iterations = spec.iterations;
  r.config_json = ConfigToJson(spec.params).dump();
  r.sweep_json = SweepToJsonText(spec.sweep);
  r.iterations_total = IterationsTotal(spec);
  r.created_at = now;
  return r;
}

}  // namespace platoonlab::study
