#include "study/study_plan.h"

#include "study/config_json.h"

namespace platoonlab::study {

Status PlanFromRow(const StudyRow& row, StudyPlan* out) {
  StudyPlan p;
  p.id = row.id;
  p.owner = row.owner;
  p.seed = row.seed;
  p.iterations = row.iterations;
  try {
    for (const auto& name : nlohmann::json::parse(row.algorithms_json)) {
      simcore::Algorithm a;
      Status s = CheckAlgorithmName(name.get<std::string>(), "algorithms", &a);
      if (!s.ok()) return Status::Corruption(s.field(), s.message());
      p.algorithms.push_back(a);
    }
    for (const auto& m : nlohmann::json::parse(row.mprs_json))
      p.mprs.push_back(m.get<double>());
    // As accepted: a range tightened since must not strand a stored study
    // (its RequestHash and idempotency key stay those of its request), and a
    // key it lacks takes the reading it was submitted under.
    if (!row.sweep_json.empty()) {
      Status sw = SweepFromJsonText(row.sweep_json, &p.sweep);
      if (!sw.ok()) return Status::Corruption(sw.field(), sw.message());
    }
    Status s = ApplyStoredConfig(nlohmann::json::parse(row.config_json),
                                 "config", &p.params);
    if (!s.ok()) return Status::Corruption(s.field(), s.message());
  } catch (const nlohmann::json::exception& e) {
    return Status::Corruption(
        "study", std::string("stored study is unreadable: ") + e.what());
  }
  *out = std::move(p);
  return Status::Ok();
}

}  // namespace platoonlab::study
