// /trajectory: one iteration of a study simulated again with its trace.
#include <set>

#include "api/handlers.h"
#include "api/json_response.h"
#include "api/query.h"
#include "api/record_codec.h"
#include "simcore/simulation.h"

namespace platoonlab::api {

ApiResponse Handlers::Trajectory(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {"algorithm", "mpr", "iteration"}))
    return *bad;
  study::StudyRow row;
  study::StudyPlan plan;
  if (auto err = LoadStudyPlan(reads_, req, &row, &plan)) return *err;
  std::vector<FieldError> errors;
  simcore::Algorithm alg = plan.algorithms[0];
  int mpr_index = 0;
  int64_t iteration = 0;
  if (auto a = req.Query("algorithm")) {
    FindAlgorithm(plan, *a, &alg, &errors);
  } else {
    errors.push_back(
        {"algorithm", "is required (one of the study's algorithms)"});
  }
  if (auto m = req.Query("mpr")) {
    FindMpr(plan, *m, &mpr_index, &errors);
  } else {
    errors.push_back({"mpr", "is required (one of the study's MPRs)"});
  }
  if (!req.Query("iteration")) {
    errors.push_back({"iteration", "is required (an integer in [0, " +
                                       std::to_string(plan.iterations - 1) +
                                       "])"});
  } else {
    QueryInt(req, "iteration", 0, plan.iterations - 1, 0, &iteration, &errors);
  }
  if (!errors.empty()) return ValidationProblem(errors);

  const double mpr = plan.mprs[mpr_index];
  simcore::Simulator sim(plan.params);
  simcore::IterationRecord record;
  std::vector<simcore::TraceSample> trace;
  sim.Run(alg, mpr, static_cast<uint64_t>(plan.seed),
          static_cast<uint64_t>(iteration), &record, &trace);
  Json cars = Json::array();
  Json samples = Json::array();
  std::set<int> seen;
  for (const simcore::TraceSample& t : trace) {
    if (seen.insert(t.car).second) {
      cars.push_back(
          {{"car", t.car}, {"type", simcore::VehicleTypeName(t.type)}});
    }
    samples.push_back(RowJson(t, TraceSampleColumns()));
  }
  Json crash_list = Json::array();
  for (const simcore::CrashRecord& c : record.crash_records)
    crash_list.push_back(RowJson(c, CrashRecordColumns()));
  Json doc = Json::object();
  doc["algorithm"] = simcore::AlgorithmName(alg);
  doc["mpr"] = mpr;
  doc["iteration"] = iteration;
  doc["stream_seed"] = record.stream_seed;
  doc["dt_s"] = plan.params.time.dt_s;
  doc["layout"] = record.layout;
  doc["steps"] = record.steps;
  doc["cars"] = std::move(cars);
  doc["samples"] = std::move(samples);
  doc["crashes"] = std::move(crash_list);
  return JsonResponse(200, doc);
}

}  // namespace platoonlab::api
