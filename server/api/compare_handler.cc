// /compare: two points of a study compared on their per-iteration records,
// paired by iteration (iteration j is the same platoon at every point), with
// the paired-statistics toolkit (study/paired_stats.h): {difference, ci95, p,
// n} of a - b.
#include <string>
#include <vector>

#include "api/handlers.h"
#include "api/json_response.h"
#include "api/query.h"
#include "simcore/format.h"
#include "study/paired_stats.h"
#include "study/points.h"
#include "study/text.h"

namespace platoonlab::api {
namespace {

namespace paired = study::paired;

constexpr const char* kMetrics[] = {
    "crash_rate", "any_crash_probability", "mean_crashes_per_iteration",
    "mean_energy_loss_per_iteration_kj", "energy_loss_per_crash_kj"};

// "SD@0.5" or "SD@0.5@hv.reaction_time_s.mean=1.2[@...]": the algorithm and
// the grid point (stored mpr_index); false (error appended) otherwise.
bool ParsePoint(const study::StudyPlan& plan, const std::string& field,
                const std::string& text, simcore::Algorithm* alg, int* grid,
                std::vector<FieldError>* errors) {
  std::vector<std::string> parts;
  for (std::string_view part : study::SplitAt(text, '@'))
    parts.emplace_back(part);
  const std::string form =
      plan.sweep.empty()
          ? "ALGORITHM@MPR (e.g. SD@0.5)"
          : "ALGORITHM@MPR@KEY=VALUE for every swept key (e.g. "
            "SD@0.5@" +
                plan.sweep[0].key + "=" +
                simcore::FormatNumber(plan.sweep[0].values[0]) + ")";
  if (parts.size() != 2 + plan.sweep.size()) {
    errors->push_back({field, Quote(text) + " is not " + form});
    return false;
  }
  if (!FindAlgorithm(plan, parts[0], alg, errors)) return false;
  int mpr_index = -1;
  std::vector<FieldError> mpr_errors;
  if (!FindMpr(plan, parts[1], &mpr_index, &mpr_errors)) {
    for (FieldError& e : mpr_errors) errors->push_back({field, e.message});
    return false;
  }
  std::vector<std::pair<std::string, double>> wanted;
  for (size_t k = 2; k < parts.size(); ++k) {
    const size_t eq = parts[k].find('=');
    double v = 0;
    if (eq == std::string::npos || !ParseReal(parts[k].substr(eq + 1), &v)) {
      errors->push_back({field, Quote(parts[k]) + " is not KEY=VALUE; " +
                                    Quote(text) + " is not " + form});
      return false;
    }
    wanted.emplace_back(parts[k].substr(0, eq), v);
  }
  const int64_t sweep_index = study::FindSweepPoint(plan.sweep, wanted);
  if (sweep_index < 0) {
    std::string valid;
    for (const study::SweepAxis& a : plan.sweep) {
      valid += (valid.empty() ? "" : "; ") + a.key + " in {";
      for (size_t i = 0; i < a.values.size(); ++i)
        valid += (i ? ", " : "") + simcore::FormatNumber(a.values[i]);
      valid += "}";
    }
    errors->push_back(
        {field, Quote(text) + " names no sweep point of this study; " + valid});
    return false;
  }
  *grid = static_cast<int>(sweep_index) * static_cast<int>(plan.mprs.size()) +
          mpr_index;
  return true;
}

struct PointSeries {
  paired::Series crashes, any, energy_kj;
};

}  // namespace

ApiResponse Handlers::Compare(ApiRequest& req) {
  if (auto bad = CheckQuery(req, {"a", "b", "metric"})) return *bad;
  study::StudyRow row;
  study::StudyPlan plan;
  if (auto err = LoadStudyPlan(reads_, req, &row, &plan)) return *err;
  std::vector<FieldError> errors;
  simcore::Algorithm alg[2] = {plan.algorithms[0], plan.algorithms[0]};
  int grid[2] = {0, 0};
  const char* names[2] = {"a", "b"};
  for (int i = 0; i < 2; ++i) {
    if (auto v = req.Query(names[i])) {
      ParsePoint(plan, names[i], *v, &alg[i], &grid[i], &errors);
    } else {
      errors.push_back({names[i], "is required: a point, e.g. SD@0.5"});
    }
  }
  const std::string metric = req.Query("metric").value_or("crash_rate");
  bool known = false;
  std::string valid;
  for (const char* m : kMetrics) {
    known = known || metric == m;
    valid += (valid.empty() ? "" : ", ") + std::string(m);
  }
  if (!known) {
    errors.push_back(
        {"metric", Quote(metric) + " is not a metric; valid: " + valid});
  }
  if (!errors.empty()) return ValidationProblem(errors);

  // Each point's iterations from 0 up to its first gap.
  PointSeries series[2];
  Status s = reads_->With([&](store::StudyStore& st) {
    for (int i = 0; i < 2; ++i) {
      PointSeries& ps = series[i];
      Status r =
          st.ForEachRecord(row.id, simcore::AlgorithmName(alg[i]), grid[i], 0,
                           [&](const simcore::IterationRecord& rec) {
                             if (rec.iteration != ps.crashes.size())
                               return false;
                             ps.crashes.push_back(rec.crashes);
                             ps.any.push_back(rec.crashes > 0 ? 1.0 : 0.0);
                             ps.energy_kj.push_back(rec.energy_loss_j / 1000.0);
                             return true;
                           });
      if (!r.ok()) return r;
    }
    return Status::Ok();
  });
  if (!s.ok()) return StatusProblem(s);
  const size_t n = std::min(series[0].crashes.size(), series[1].crashes.size());
  paired::Estimate e;
  if (metric == "energy_loss_per_crash_kj") {
    e = paired::RatioDifference(
        paired::RatioOfSums(series[0].energy_kj, series[0].crashes, n),
        paired::RatioOfSums(series[1].energy_kj, series[1].crashes, n), n);
  } else if (metric == "mean_energy_loss_per_iteration_kj") {
    e = paired::PairedDifference(series[0].energy_kj, series[1].energy_kj);
  } else if (metric == "any_crash_probability") {
    e = paired::PairedDifference(series[0].any, series[1].any);
  } else {
    // crash_rate: crashes per follower (docs/summary.md).
    const double followers =
        metric == "crash_rate"
            ? std::max(1, plan.params_at(grid[0]).platoon.n_vehicles - 1)
            : 1;
    e = paired::PairedDifference(series[0].crashes, series[1].crashes,
                                 1.0 / followers);
  }
  Json doc = Json::object();
  doc["a"] = req.Query("a").value_or("");
  doc["b"] = req.Query("b").value_or("");
  doc["metric"] = metric;
  doc["n"] = static_cast<int64_t>(n);
  if (!e.defined || n == 0) {
    doc["difference"] = nullptr;
    doc["ci95"] = nullptr;
    doc["p"] = nullptr;
    doc["note"] = n == 0 ? "no iteration recorded at both points yet"
                         : "not estimable (no crash at a point)";
  } else {
    const paired::Interval ci = paired::NormalInterval(e.estimate, e.se);
    doc["difference"] = e.estimate;
    doc["ci95"] = Json::array({ci.lo, ci.hi});
    doc["p"] = paired::TwoSidedP(e.estimate, e.se);
  }
  doc["paired"] =
      "a - b over iterations 0..n-1 of both points (the same platoons), "
      "normal 95 % interval of the mean difference (delta method for "
      "energy_loss_per_crash_kj)";
  return JsonResponse(200, doc);
}

}  // namespace platoonlab::api
