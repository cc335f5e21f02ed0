// /trajectory: one iteration of a study simulated again with its trace.
#include <future>
#include <memory>
#include <set>

#include "api/handlers.h"
#include "api/json_response.h"
#include "api/query.h"
#include "api/record_codec.h"
#include "simcore/format.h"
#include "simcore/simulation.h"
#include "study/cost_model.h"

namespace platoonlab::api {
namespace {

using simcore::FormatNumber;

// The answer's text, written sample by sample: the trace is the only large
// part, and one small JSON object at a time keeps the memory to the trace and
// the text (docs/api.md states the bound).
std::string TrajectoryText(const study::StudyPlan& plan, simcore::Algorithm alg,
                           int grid, int64_t iteration) {
  const double mpr = plan.mpr_of(grid);
  const simcore::Params params = plan.params_at(grid);
  simcore::Simulator sim(params);
  simcore::IterationRecord record;
  std::vector<simcore::TraceSample> trace;
  sim.Run(alg, mpr, static_cast<uint64_t>(plan.seed),
          static_cast<uint64_t>(iteration), &record, &trace);
  Json cars = Json::array();
  std::set<int> seen;
  for (const simcore::TraceSample& t : trace) {
    if (seen.insert(t.car).second) {
      cars.push_back(
          {{"car", t.car}, {"type", simcore::VehicleTypeName(t.type)}});
    }
  }
  Json crash_list = Json::array();
  for (const simcore::CrashRecord& c : record.crash_records)
    crash_list.push_back(RowJson(c, CrashRecordColumns()));
  Json doc = Json::object();
  doc["algorithm"] = simcore::AlgorithmName(alg);
  doc["mpr"] = mpr;
  if (!plan.sweep.empty()) doc["sweep"] = SweepValuesJson(plan, grid);
  doc["iteration"] = iteration;
  doc["stream_seed"] = record.stream_seed;
  doc["dt_s"] = params.time.dt_s;
  doc["layout"] = record.layout;
  doc["steps"] = record.steps;
  doc["cars"] = std::move(cars);
  doc["samples"] = Json::array();
  doc["crashes"] = std::move(crash_list);
  auto dump = [](const Json& j) {
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  };
  // One string, written once: the document around an empty sample list,
  // the samples spliced in as they are written (no second copy of the text).
  const std::string frame = dump(doc);
  const std::string marker = "\"samples\":[]";
  const size_t at = frame.find(marker);
  std::string text;
  text.reserve(frame.size() + trace.size() * 170 + 2);
  text.append(frame, 0, at);
  text += "\"samples\":[";
  for (size_t i = 0; i < trace.size(); ++i) {
    if (i > 0) text += ',';
    text += dump(RowJson(trace[i], TraceSampleColumns()));
  }
  text += ']';
  text.append(frame, at + marker.size());
  text += '\n';
  return text;
}

}  // namespace

ApiResponse Handlers::Trajectory(ApiRequest& req) {
  std::set<std::string> allowed = {"algorithm", "mpr", "iteration"};
  allowed.merge(SweepQueryNames(req));  // checked against the study below
  if (auto bad = CheckQuery(req, allowed)) return *bad;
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
  if (!req.Query("mpr")) {
    errors.push_back({"mpr", "is required (one of the study's MPRs)"});
  } else {
    // With a sweep, every swept key names its value: one point.
    std::vector<int> grid;
    bool filtered = false;
    if (FindGridPoints(plan, req, &grid, &filtered, &errors)) {
      if (grid.size() == 1) {
        mpr_index = grid[0];
      } else {
        for (const study::SweepAxis& a : plan.sweep) {
          if (!req.Query(kSweepQueryPrefix + a.key)) {
            errors.push_back(
                {kSweepQueryPrefix + a.key,
                 "is required (one of the study's values of " + a.key + ")"});
          }
        }
      }
    }
  }
  if (!req.Query("iteration")) {
    errors.push_back({"iteration", "is required (an integer in [0, " +
                                       std::to_string(plan.iterations - 1) +
                                       "])"});
  } else {
    QueryInt(req, "iteration", 0, plan.iterations - 1, 0, &iteration, &errors);
  }
  if (!errors.empty()) return ValidationProblem(errors);

  const simcore::Params point_params = plan.params_at(mpr_index);
  // Bounded by the cost model before any work: the iteration's weighted
  // steps and its samples (the trace, then one JSON object per sample).
  const study::TrajectoryCost cost =
      study::EstimateTrajectory(alg, point_params);
  const study::CostLimits& limits = options_.limits;
  if (cost.cost > limits.max_trajectory_cost ||
      cost.samples > limits.max_trajectory_samples) {
    return Problem(
        422, "this iteration may run " +
                 std::to_string(study::MaxSteps(point_params)) + " steps of " +
                 std::to_string(point_params.platoon.n_vehicles) +
                 " cars: up to " + std::to_string(cost.samples) +
                 " samples and a cost of " + FormatNumber(cost.cost) +
                 " vehicle-steps; /trajectory answers at most " +
                 std::to_string(limits.max_trajectory_samples) +
                 " samples and " + FormatNumber(limits.max_trajectory_cost) +
                 " vehicle-steps: run it with 'platoonlab trace' instead");
  }
  // The answer is a function of the stored configuration and the query, so
  // its ETag is known before the work (and If-None-Match spares it). A change
  // of the model or of this document's fields must bump "trajectory/1".
  const std::string etag = BodyEtag(
      "trajectory/1 " + row.config_json + " " + std::to_string(plan.seed) +
      " " + simcore::AlgorithmName(alg) + " " + std::to_string(mpr_index) +
      " " + std::to_string(iteration));
  if (std::optional<ApiResponse> not_modified = NotModified(req, etag))
    return *not_modified;

  // Off the HTTP threads: a bounded pool (full: 503, try again).
  auto result = std::make_shared<std::promise<std::string>>();
  std::future<std::string> body = result->get_future();
  const bool admitted =
      trajectories_->TrySubmit([result, alg, mpr_index, iteration, plan] {
        try {
          result->set_value(TrajectoryText(plan, alg, mpr_index, iteration));
        } catch (...) {
          result->set_exception(std::current_exception());
        }
      });
  if (!admitted) {
    ApiResponse busy =
        Problem(503, std::to_string(trajectories_->capacity()) +
                         " trajectories are being computed; try again shortly");
    busy.SetHeader("Retry-After", std::to_string(kRetryAfterS));
    return busy;
  }
  ApiResponse r;
  r.body = body.get();  // rethrows what the work threw (the router: 500)
  r.SetHeader("ETag", etag);
  return r;
}

}  // namespace platoonlab::api
