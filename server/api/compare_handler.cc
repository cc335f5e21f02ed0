// /compare: two points of a study compared on their per-iteration records,
// paired by iteration (iteration j is the same platoon at every point), with
// the paired-statistics toolkit (study/paired_stats.h): {difference, ci95, p,
// n} of a - b; /differences: every point (or those its filters name) against
// one baseline point in one request.
#include <set>
#include <string>
#include <vector>

#include "api/handlers.h"
#include "api/json_response.h"
#include "api/query.h"
#include "simcore/format.h"
#include "study/paired_stats.h"
#include "study/points.h"
#include "study/sweep.h"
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

// A point's iterations from 0 up to its first gap.
Status ReadSeries(store::StudyStore& st, int64_t study_id,
                  simcore::Algorithm alg, int grid, PointSeries* ps) {
  return st.ForEachRecord(study_id, simcore::AlgorithmName(alg), grid, 0,
                          [&](const simcore::IterationRecord& rec) {
                            if (rec.iteration != ps->crashes.size())
                              return false;
                            ps->crashes.push_back(rec.crashes);
                            ps->any.push_back(rec.crashes > 0 ? 1.0 : 0.0);
                            ps->energy_kj.push_back(rec.energy_loss_j / 1000.0);
                            return true;
                          });
}

// `metric` of a - b over their first n iterations (paired); crash_rate per
// follower of each point (docs/summary.md).
paired::Estimate EstimateOf(const study::StudyPlan& plan,
                            const std::string& metric, const PointSeries& a,
                            int grid_a, const PointSeries& b, int grid_b,
                            size_t n) {
  if (metric == "energy_loss_per_crash_kj") {
    return paired::RatioDifference(
        paired::RatioOfSums(a.energy_kj, a.crashes, n),
        paired::RatioOfSums(b.energy_kj, b.crashes, n), n);
  }
  if (metric == "mean_energy_loss_per_iteration_kj")
    return paired::PairedDifference(a.energy_kj, b.energy_kj);
  if (metric == "any_crash_probability")
    return paired::PairedDifference(a.any, b.any);
  if (metric != "crash_rate")
    return paired::PairedDifference(a.crashes, b.crashes);
  const auto followers = [&](int g) {
    return static_cast<double>(
        std::max(1, plan.params_at(g).platoon.n_vehicles - 1));
  };
  const double fa = followers(grid_a), fb = followers(grid_b);
  if (fa == fb) return paired::PairedDifference(a.crashes, b.crashes, 1 / fa);
  // A swept platoon size: each point's crashes per its own followers.
  paired::Series ra(a.crashes.begin(), a.crashes.begin() + n),
      rb(b.crashes.begin(), b.crashes.begin() + n);
  for (double& v : ra) v /= fa;
  for (double& v : rb) v /= fb;
  return paired::PairedDifference(ra, rb);
}

// The metric named by ?metric= (crash_rate when absent); false (error
// appended) for an unknown one.
bool FindMetric(const ApiRequest& req, std::string* metric,
                std::vector<FieldError>* errors) {
  *metric = req.Query("metric").value_or("crash_rate");
  std::string valid;
  for (const char* m : kMetrics) {
    if (*metric == m) return true;
    valid += (valid.empty() ? "" : ", ") + std::string(m);
  }
  errors->push_back(
      {"metric", Quote(*metric) + " is not a metric; valid: " + valid});
  return false;
}

// difference, ci95 and p of `e` over n iterations into `doc` (nulls and a
// note when not estimable).
void PutEstimate(const paired::Estimate& e, size_t n, Json* doc) {
  (*doc)["n"] = static_cast<int64_t>(n);
  if (!e.defined || n == 0) {
    (*doc)["difference"] = nullptr;
    (*doc)["ci95"] = nullptr;
    (*doc)["p"] = nullptr;
    (*doc)["note"] = n == 0 ? "no iteration recorded at both points yet"
                            : "not estimable (no crash at a point)";
    return;
  }
  const paired::Interval ci = paired::NormalInterval(e.estimate, e.se);
  (*doc)["difference"] = e.estimate;
  (*doc)["ci95"] = Json::array({ci.lo, ci.hi});
  (*doc)["p"] = paired::TwoSidedP(e.estimate, e.se);
}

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
  std::string metric;
  FindMetric(req, &metric, &errors);
  if (!errors.empty()) return ValidationProblem(errors);

  PointSeries series[2];
  Status s = reads_->With([&](store::StudyStore& st) {
    for (int i = 0; i < 2; ++i) {
      Status r = ReadSeries(st, row.id, alg[i], grid[i], &series[i]);
      if (!r.ok()) return r;
    }
    return Status::Ok();
  });
  if (!s.ok()) return StatusProblem(s);
  const size_t n = std::min(series[0].crashes.size(), series[1].crashes.size());
  const paired::Estimate e =
      EstimateOf(plan, metric, series[0], grid[0], series[1], grid[1], n);
  Json doc = Json::object();
  doc["a"] = req.Query("a").value_or("");
  doc["b"] = req.Query("b").value_or("");
  doc["metric"] = metric;
  PutEstimate(e, n, &doc);
  doc["paired"] =
      "a - b over iterations 0..n-1 of both points (the same platoons), "
      "normal 95 % interval of the mean difference (delta method for "
      "energy_loss_per_crash_kj)";
  return JsonResponse(200, doc);
}

// ---- /differences: every point against one baseline point (issue 20's
// heatmap "difference to the baseline point"), one pass over the records.

ApiResponse Handlers::Differences(ApiRequest& req) {
  std::set<std::string> allowed = {"baseline", "metric", "algorithm", "mpr"};
  allowed.merge(SweepQueryNames(req));  // checked against the study below
  if (auto bad = CheckQuery(req, allowed)) return *bad;
  study::StudyRow row;
  study::StudyPlan plan;
  if (auto err = LoadStudyPlan(reads_, req, &row, &plan)) return *err;
  std::vector<FieldError> errors;
  simcore::Algorithm base_alg = plan.algorithms[0];
  int base_grid = 0;
  if (auto v = req.Query("baseline")) {
    ParsePoint(plan, "baseline", *v, &base_alg, &base_grid, &errors);
  } else {
    errors.push_back({"baseline", "is required: a point, e.g. SD@0.5"});
  }
  std::string metric;
  FindMetric(req, &metric, &errors);
  std::vector<simcore::Algorithm> algorithms = plan.algorithms;
  if (auto a = req.Query("algorithm")) {
    simcore::Algorithm alg;
    if (FindAlgorithm(plan, *a, &alg, &errors)) algorithms = {alg};
  }
  std::vector<int> grids;
  bool filtered = false;
  FindGridPoints(plan, req, &grids, &filtered, &errors);
  if (!errors.empty()) return ValidationProblem(errors);
  if (!filtered) {
    grids.clear();
    for (int g = 0; g < plan.grid_points(); ++g) grids.push_back(g);
  }
  // The answer's size is bounded: one algorithm at one MPR (at most
  // kMaxSweepPoints entries) always fits.
  const int64_t answered = static_cast<int64_t>(algorithms.size()) *
                           static_cast<int64_t>(grids.size());
  if (answered > study::kMaxSweepPoints) {
    return ValidationProblem(
        {{"algorithm", "the study has " + std::to_string(answered) +
                           " points, over the " +
                           std::to_string(study::kMaxSweepPoints) +
                           " one answer holds: name an algorithm and an mpr "
                           "(or sweep.<key> values)"}});
  }

  // The baseline's series, then each point's in turn: the records of every
  // point named are read once, one point's series held at a time.
  Json points = Json::array();
  Status s = reads_->With([&](store::StudyStore& st) {
    PointSeries base;
    Status r = ReadSeries(st, row.id, base_alg, base_grid, &base);
    if (!r.ok()) return r;
    for (simcore::Algorithm alg : algorithms) {
      for (int g : grids) {
        PointSeries ps;
        if (alg == base_alg && g == base_grid) {
          ps = base;
        } else {
          r = ReadSeries(st, row.id, alg, g, &ps);
          if (!r.ok()) return r;
        }
        const size_t n = std::min(ps.crashes.size(), base.crashes.size());
        Json p = Json::object();
        std::string name = std::string(simcore::AlgorithmName(alg)) + "@" +
                           simcore::FormatNumber(plan.mpr_of(g));
        for (const auto& [key, value] : plan.sweep_values_at(g))
          name += "@" + key + "=" + simcore::FormatNumber(value);
        p["point"] = name;
        p["algorithm"] = simcore::AlgorithmName(alg);
        p["mpr"] = plan.mpr_of(g);
        if (!plan.sweep.empty()) p["sweep"] = SweepValuesJson(plan, g);
        PutEstimate(EstimateOf(plan, metric, ps, g, base, base_grid, n), n, &p);
        points.push_back(std::move(p));
      }
    }
    return Status::Ok();
  });
  if (!s.ok()) return StatusProblem(s);
  Json doc = Json::object();
  doc["baseline"] = req.Query("baseline").value_or("");
  doc["metric"] = metric;
  doc["paired"] =
      "point - baseline over iterations 0..n-1 of both (the same platoons), "
      "normal 95 % interval of the mean difference (delta method for "
      "energy_loss_per_crash_kj), as /compare?a=point&b=baseline";
  doc["points"] = std::move(points);
  return JsonResponse(200, doc);
}

}  // namespace platoonlab::api
